"""Schemathesis hooks of scripts/schemathesis.sh.

`DELETE /v1/jobs/{id}` of a queued or running job cancels it (200 or 202) and the job stays,
`cancelled`, so that whoever follows it sees how it ended (openapi.yaml, cancelJob); only a job that
has ended is deleted (204). Schemathesis's `use_after_free` takes every 2xx DELETE for a deletion.
This check replaces it (scripts/schemathesis.sh runs every check but the built-in
`use_after_free`): the same check on every operation, except that a job read after its
cancellation that says it is `cancelled` (or, for a running one still stopping, `cancel_requested`)
is what the spec promises. Any other read of a deleted
resource (a job deleted with 204 that still answers, a cancelled job that is not `cancelled`, a
deleted demonstration or sign) fails as it would.
"""

import json

import schemathesis
from schemathesis.openapi.checks import UseAfterFree
from schemathesis.specs.openapi.checks import use_after_free

JOB_READS = {("GET", "/v1/jobs/{id}"), ("GET", "/v1/jobs/{id}/events")}


def _says_cancelled(response) -> bool:
    text = response.content.decode("utf-8", "replace")
    if response.headers.get("content-type", [""])[0].startswith("text/event-stream"):
        # The stream's first event is `status` with the job.
        for line in text.splitlines():
            if line.startswith("data:"):
                text = line[len("data:"):].strip()
                break
    try:
        job = json.loads(text)
    except (ValueError, AttributeError):
        return False
    # A running job asked to stop (202) is `running` with `cancel_requested` until its method stops.
    return isinstance(job, dict) and (job.get("status") == "cancelled" or job.get("cancel_requested") is True)


@schemathesis.check
def use_after_free_but_cancel(ctx, response, case):
    try:
        return use_after_free(ctx, response, case)
    except UseAfterFree:
        job_read = (case.operation.method.upper(), case.operation.path) in JOB_READS
        if job_read and _says_cancelled(response):
            return None
        raise
