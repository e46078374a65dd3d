openapi: 3.1.0
info:
  title: signmotion
  version: 0.1.0
  summary: Retarget sign-language demonstrations to a dual-arm robot with dexterous hands.
  description: |
    Store a human demonstration, queue a retargeting job, follow it, and get the robot's joint
    trajectory; browse the built-in sign dictionary. Errors are `application/problem+json` (RFC 9457)
    documents whose `path` and `frame` members say where a body was wrong.

    API keys (`Authorization: Bearer <key>` or `X-API-Key`). When the instance has keys configured,
    every write needs one (401 with `WWW-Authenticate: Bearer` otherwise): storing or deleting a
    demonstration, queueing, cancelling or deleting a job, changing the dictionary; reads stay open
    to everyone. A demonstration and a job belong to the key that created them: another key may
    read and use them but not cancel or delete them (403). Rows created without a key (before keys were
    configured) belong to no key, and any key may change them; so may rows of a key since removed
    from the configuration (rotated keys). With no keys configured, writes to
    demonstrations and jobs are anonymous and the sign dictionary is read-only (403); such an
    instance listens on loopback only, unless its operator started it with `--allow-anonymous`.
  license:
    name: MIT OR Apache-2.0
servers:
  - url: http://127.0.0.1:8080

tags:
  - name: demonstrations
  - name: jobs
  - name: signs
  - name: robots
  - name: operations

paths:
  /v1/demonstrations:
    post:
      tags: [demonstrations]
      summary: Store a demonstration
      description: >-
        The native JSON format (`signmotion.demonstration/v1`, `application/json`), a mocap CSV
        (`text/csv`, the layout of `signmotion import`) or a MediaPipe Holistic clip
        (`application/x-pose`, or `application/octet-stream` as a browser labels a file it does not
        know); those four media types are the ones read (parameters such as `charset` aside), and
        any other is a 415. A body the chosen importer cannot read is a 422 whose `path` says where
        (for a CSV its line and column; for a `.pose` clip the frame, where one is concerned), or a
        400 for malformed JSON. The query parameters are the input
        options of the command line's `import`, `retarget` and `evaluate`, one set defined once
        (src/input.rs): `--hand-offset` is `hand_offset` here, and so on. Where an estimate is ill
        conditioned the demonstration is stored with `warnings` saying what was assumed, unless
        `strict` asks for a refusal.
      operationId: createDemonstration
      security: [{ bearer: [] }, { apiKey: [] }, {}]
      parameters:
        - name: name
          in: query
          description: Name of the demonstration (CSV and `.pose`).
          schema: { type: string }
        - name: mirror
          in: query
          description: CSV of one arm - build the other by mirroring it through the sagittal plane (y -> -y); a 422 for a `.pose` clip.
          schema: { type: boolean, default: false }
        - name: rate_hz
          in: query
          description: CSV without a `t` column - its sampling rate (Hz); `rate` is accepted too.
          schema: { type: number, minimum: 0.1, maximum: 10000, default: 30 }
        - name: frame
          in: query
          description: CSV - the frame its positions are in.
          schema: { type: string, enum: [robot_base, torso], default: robot_base }
        - name: hand_offset
          in: query
          description: >-
            CSV - the rigid body's hand-frame offset - `estimate` (from the forearm direction;
            where that is ill conditioned, the default identity with a `hand_offset_default`
            warning), `identity`, or a quaternion `w,x,y,z` (R_canonical = R_body * R_offset);
            anything else is a 400.
          schema:
            type: string
            default: estimate
            pattern: '^(estimate|identity|[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?(,[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?){3})$'
        - name: column_major
          in: query
          description: CSV - its R00..R22 columns are column-major.
          schema: { type: boolean, default: false }
        - name: glove_calibration
          in: query
          description: >-
            CSV with glove columns - the glove angles' ranges (paper Eq. 8) as JSON
            `{"min": [...], "max": [...]}` (URL-encoded); anything else is a 400.
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                required: [min, max]
                properties:
                  min: { type: array, items: { type: number } }
                  max: { type: array, items: { type: number } }
        - name: max_frames
          in: query
          description: Largest number of frames accepted (more is a 422).
          schema: { type: integer, minimum: 2, maximum: 1000000, default: 20000 }
        - name: strict
          in: query
          description: >-
            Refuse (422) where an estimate is ill conditioned - the CSV hand-frame offset, an
            estimated upper arm that wanders - instead of storing the demonstration with warnings.
          schema: { type: boolean, default: false }
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: '#/components/schemas/Demonstration' }
            examples:
              raise-right-hand:
                summary: Three frames in the torso frame; the right hand rises and comes back down.
                # The same demonstration is the example of createJob, createSign and putSign (YAML aliases).
                value: &demonstration-example
                  format: signmotion.demonstration/v1
                  name: raise-right-hand
                  frame: torso
                  source: synthetic
                  frames:
                    - t: 0.0
                      left: { wrist: [0.3087, 0.22, -0.2688], wrist_quat: [0.99875, 0.0, -0.049979, 0.0], elbow: [0.05, 0.22, -0.2948], shoulder: [0.0, 0.18, 0.0] }
                      right: { wrist: [0.31, -0.22, -0.2948], wrist_quat: [1.0, 0.0, 0.0, 0.0], elbow: [0.05, -0.22, -0.2948], shoulder: [0.0, -0.18, 0.0] }
                    - t: 1.0
                      left: { wrist: [0.3087, 0.22, -0.2688], wrist_quat: [0.99875, 0.0, -0.049979, 0.0], elbow: [0.05, 0.22, -0.2948], shoulder: [0.0, 0.18, 0.0] }
                      right: { wrist: [0.2646, -0.22, -0.148], wrist_quat: [0.955336, 0.0, -0.29552, 0.0], elbow: [0.05, -0.22, -0.2948], shoulder: [0.0, -0.18, 0.0] }
                    - t: 2.0
                      left: { wrist: [0.3087, 0.22, -0.2688], wrist_quat: [0.99875, 0.0, -0.049979, 0.0], elbow: [0.05, 0.22, -0.2948], shoulder: [0.0, 0.18, 0.0] }
                      right: { wrist: [0.31, -0.22, -0.2948], wrist_quat: [1.0, 0.0, 0.0, 0.0], elbow: [0.05, -0.22, -0.2948], shoulder: [0.0, -0.18, 0.0] }
          text/csv:
            schema: { type: string }
            examples:
              wave:
                summary: >-
                  A mocap CSV of both arms, three frames with a time column (frames 0, 30 and 60
                  of the repository's assets/samples/wave.csv, the right arm its mirror image).
                value: |
                  t,l_wrist_x,l_wrist_y,l_wrist_z,l_wrist_qw,l_wrist_qx,l_wrist_qy,l_wrist_qz,l_elbow_x,l_elbow_y,l_elbow_z,r_wrist_x,r_wrist_y,r_wrist_z,r_wrist_qw,r_wrist_qx,r_wrist_qy,r_wrist_qz,r_elbow_x,r_elbow_y,r_elbow_z
                  0.000000,0.308701,0.220000,-0.268843,0.998750,0.000000,-0.049979,0.000000,0.050000,0.220000,-0.294800,0.308701,-0.220000,-0.268843,0.998750,0.000000,-0.049979,0.000000,0.050000,-0.220000,-0.294800
                  1.000000,0.211619,0.220000,-0.091135,0.900447,0.000000,-0.434966,0.000000,0.050000,0.220000,-0.294800,0.211619,-0.220000,-0.091135,0.900447,0.000000,-0.434966,0.000000,0.050000,-0.220000,-0.294800
                  2.000000,0.308701,0.220000,-0.268843,0.998750,0.000000,-0.049979,0.000000,0.050000,0.220000,-0.294800,0.308701,-0.220000,-0.268843,0.998750,0.000000,-0.049979,0.000000,0.050000,-0.220000,-0.294800
          application/x-pose:
            schema: { type: string, format: binary }
            examples:
              clip: &pose-example
                summary: A `.pose` file (binary, so no literal value here).
                description: >-
                  The pose-format project's binary layout (crates/core/src/pose/format.rs), as its
                  MediaPipe Holistic writer makes it: a header naming the components (such as
                  `POSE_WORLD_LANDMARKS`) and their points, then the frames. Send the file's bytes as they are:
                  `curl --data-binary @clip.pose -H 'Content-Type: application/x-pose'`.
          application/octet-stream:
            schema: { type: string, format: binary }
            examples:
              clip: *pose-example
      responses:
        '201':
          description: Stored.
          headers:
            Location: { $ref: '#/components/headers/Location' }
          content:
            application/json:
              schema: { $ref: '#/components/schemas/DemonstrationSummary' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '408': { $ref: '#/components/responses/RequestTimeout' }
        '413': { $ref: '#/components/responses/PayloadTooLarge' }
        '415': { $ref: '#/components/responses/UnsupportedMediaType' }
        '422': { $ref: '#/components/responses/Unprocessable' }
        '503': { $ref: '#/components/responses/Unavailable' }
    get:
      tags: [demonstrations]
      summary: List demonstrations, newest first
      operationId: listDemonstrations
      parameters:
        - $ref: '#/components/parameters/limit'
        - $ref: '#/components/parameters/offset'
      responses:
        '200':
          description: A page.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/DemonstrationPage' }
        '400': { $ref: '#/components/responses/BadRequest' }

  /v1/demonstrations/{id}:
    get:
      tags: [demonstrations]
      summary: Get a demonstration
      operationId: getDemonstration
      parameters:
        - $ref: '#/components/parameters/id'
      responses:
        '200':
          description: The summary with the demonstration.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/DemonstrationDocument' }
        '404': { $ref: '#/components/responses/NotFound' }
    delete:
      tags: [demonstrations]
      summary: Delete a demonstration
      description: >-
        The demonstration goes, and with it the finished jobs made from it (whichever key made
        them) and their results: a job cannot outlive its input. Refused with 409 while a job
        queued or running uses it (the detail names them: cancel them first) or while a sign of the
        dictionary shows it (remove the sign instead). Deleted for good: a restart does not bring
        it back.
      operationId: deleteDemonstration
      security: [{ bearer: [] }, { apiKey: [] }, {}]
      parameters:
        - $ref: '#/components/parameters/id'
      responses:
        '204': { description: Deleted. }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/NotOwner' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409': { $ref: '#/components/responses/Conflict' }

  /v1/jobs:
    post:
      tags: [jobs]
      summary: Queue a retargeting job
      description: |
        Give exactly one of `demonstration_id` and `demonstration`. With an `Idempotency-Key`, a retried
        request returns the job the first one made (`Idempotent-Replayed: true`); the same key with a
        different body is 422. Each API key has its own Idempotency-Keys. A key may have `--max-jobs-per-key` jobs queued or running at once
        (default 100); one more is 429 with Retry-After. Jobs made without a key (an instance with
        no keys configured) are bounded by the queue size alone (503 when it is full).
      operationId: createJob
      security: [{ bearer: [] }, { apiKey: [] }, {}]
      parameters:
        - name: Idempotency-Key
          in: header
          schema: { type: string, minLength: 1, maxLength: 255 }
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: '#/components/schemas/JobRequest' }
            examples:
              stored:
                summary: Retarget a stored demonstration (its id from `POST /v1/demonstrations`) with `dmp` at 100 path points.
                value: { demonstration_id: 8f14e45f-ceea-467f-a0e6-c1b2a7f0c2d1, method: dmp, options: { points: 100 } }
              inline:
                summary: Send the demonstration itself (it is stored too); the defaults for the rest.
                value: { demonstration: *demonstration-example }
      responses:
        '202':
          description: Queued (or the job of an earlier request with the same Idempotency-Key).
          headers:
            Location: { $ref: '#/components/headers/Location' }
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Job' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '408': { $ref: '#/components/responses/RequestTimeout' }
        '413': { $ref: '#/components/responses/PayloadTooLarge' }
        '415': { $ref: '#/components/responses/UnsupportedMediaType' }
        '422': { $ref: '#/components/responses/Unprocessable' }
        '429': { $ref: '#/components/responses/QuotaExceeded' }
        '503': { $ref: '#/components/responses/Unavailable' }
    get:
      tags: [jobs]
      summary: List jobs, newest first
      operationId: listJobs
      parameters:
        - name: status
          in: query
          description: Only jobs with this status.
          schema: { type: string, enum: [queued, running, succeeded, failed, cancelled] }
        - $ref: '#/components/parameters/limit'
        - $ref: '#/components/parameters/offset'
      responses:
        '200':
          description: A page.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/JobPage' }
        '400': { $ref: '#/components/responses/BadRequest' }

  /v1/jobs/{id}:
    get:
      tags: [jobs]
      summary: A job's status and progress
      operationId: getJob
      parameters:
        - $ref: '#/components/parameters/id'
      responses:
        '200':
          description: The job.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Job' }
        '404': { $ref: '#/components/responses/NotFound' }
    delete:
      tags: [jobs]
      summary: Cancel a job, or delete a finished one
      description: >-
        A queued job is cancelled at once (200); a running one stops at its next check (202); both
        stay, `cancelled`, so that whoever follows them sees how they ended. A job that has ended
        (succeeded, failed, cancelled) is deleted with its result (204): a second DELETE of a
        cancelled job removes it. A job that holds a sign's cached trajectory is kept (409); it is
        dropped when the sign is replaced or removed. Only the key that created the job may (403 for
        another key). Deleted for good: a restart does not bring it back.
      operationId: cancelJob
      security: [{ bearer: [] }, { apiKey: [] }, {}]
      parameters:
        - $ref: '#/components/parameters/id'
      responses:
        '200':
          description: Cancelled.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Job' }
        '204': { description: The finished job and its result are deleted. }
        '202':
          description: Cancellation requested; the job ends `cancelled` shortly.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Job' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/NotOwner' }
        '404': { $ref: '#/components/responses/NotFound' }
        '409': { $ref: '#/components/responses/Conflict' }

  /v1/jobs/{id}/events:
    get:
      tags: [jobs]
      summary: Follow a job (Server-Sent Events)
      description: |
        First a `status` event with the job; then `progress` events (data: Progress) and a `status`
        event on every change of status. The stream ends after a final status (succeeded, failed,
        cancelled), or when the server shuts down.
      operationId: jobEvents
      parameters:
        - $ref: '#/components/parameters/id'
      responses:
        '200':
          description: >-
            The event stream. Its schema describes one event (as Open API 3.2's `itemSchema` does):
            `data` is a JSON document, the Job for `status`, a Progress for `progress`.
          content:
            text/event-stream:
              schema:
                type: object
                required: [event, data]
                properties:
                  event: { type: string, enum: [status, progress] }
                  data: { type: string, contentMediaType: application/json }
                  id: { type: string }
                  retry: { type: integer, minimum: 0 }
        '404': { $ref: '#/components/responses/NotFound' }

  /v1/jobs/{id}/trajectory:
    get:
      tags: [jobs]
      summary: The result of a succeeded job, or an output a robot can run
      description: |
        The format is `format` when given (it wins over `Accept`), else the one `Accept` names
        (`text/csv`, `application/yaml`, `application/zip`, `application/vnd.ros.joint-trajectory+json`,
        `application/vnd.signmotion.inspire+json`; `application/json`, a wildcard or no `Accept` give
        JSON):

        - `json`: the result document; with `rate`, the samples (`signmotion.sampled/v1`).
        - `csv`: `time`, then one column per joint (rad) at the path points; with `rate`, the samples
          with `NAME.velocity` (rad/s) and `NAME.acceleration` (rad/s²) columns.
        - `joint-trajectory`, `joint-trajectory-yaml`: ROS 2 `trajectory_msgs/msg/JointTrajectory`
          (`group`: one message for all joints, one per arm and hand, or one group's), for
          ros2_control's joint_trajectory_controller or a FollowJointTrajectory goal's `trajectory`.
        - `rapid`: a zip of two ABB RAPID modules for YuMi, `T_ROB_L.mod` and `T_ROB_R.mod`:
          jointtargets in degrees (`[[j1..j6],[eax_a = j7, 9E9 x5]]`), one `MoveAbsJ … \ID:=n, v1000
          \T:=dt, z1, tool0;` per sample between `SyncMoveOn` and `SyncMoveOff`, the same sync ids in
          both; limits checked in degrees before writing.
        - `inspire`, `inspire-csv`: per hand the six actuators' targets (little, ring, middle, index,
          thumb bend, thumb rotation) in command units 0-1000 (1000 open, 0 closed; each joint's URDF
          range mapped linearly, an assumption the document states with its mapping).

        Every format but the plain `json` and `csv` is sampled at `rate` Hz (default 100; 25 for
        `rapid`) from a clamped cubic spline through the path points (zero end velocities;
        shape-preserving PCHIP for a joint whose spline would leave a position limit), uniformly slowed
        down when a velocity limit would be exceeded: `X-Signmotion-Time-Scale` says by how much (1:
        not at all). The robot model has no acceleration limits; none are enforced.
      operationId: getJobTrajectory
      parameters:
        - $ref: '#/components/parameters/id'
        - name: format
          in: query
          description: The output (see above); without it, `Accept` decides.
          schema:
            type: string
            enum: [json, csv, joint-trajectory, joint-trajectory-yaml, rapid, inspire, inspire-csv]
          example: joint-trajectory
        - name: rate
          in: query
          description: Sampling rate (Hz). Default 100, 25 for `rapid`; `json` and `csv` are the path points without it.
          schema: { type: number, minimum: 1, maximum: 1000 }
          example: 100
        - name: group
          in: query
          description: >-
            Joints of the `joint-trajectory` formats (the others ignore it): `all` (default, one
            message), `split` (an object of four messages, `left_arm`, `right_arm`, `left_hand`,
            `right_hand`), or one of those groups.
          schema: { type: string, enum: [all, split, left_arm, right_arm, left_hand, right_hand] }
          example: split
      responses:
        '200':
          description: The trajectory in the format asked.
          headers:
            X-Signmotion-Rate:
              description: The sampling rate used (Hz); absent for the plain result document and CSV.
              schema: { type: number }
            X-Signmotion-Time-Scale:
              description: >-
                The uniform slow-down applied to keep within the velocity limits: the samples' times
                are the path points' times times this (1: the trajectory's own timing).
              schema: { type: number, minimum: 1 }
            Content-Disposition:
              description: A file name for the download (sampled formats).
              schema: { type: string }
          content:
            application/json:
              schema:
                oneOf:
                  - { $ref: '#/components/schemas/Outcome' }
                  - { $ref: '#/components/schemas/SampledTrajectory' }
              examples:
                sampled:
                  summary: '?format=json&rate=100 (abridged: 2 of 26 joints, 2 samples)'
                  value:
                    format: signmotion.sampled/v1
                    robot: yumi-inspire
                    interpolation: clamped cubic spline with zero end velocities (C2); the joints in shape_preserving by PCHIP (C1), their spline having left a position limit
                    joint_names: [yumi_joint_1_l, yumi_joint_2_l]
                    rate: 100
                    time_scale: 1
                    acceleration_limited: false
                    shape_preserving: []
                    knot_times: [0, 0.06]
                    times: [0, 0.01]
                    positions: [[-1.5, -1.5], [-1.4999, -1.4998]]
                    velocities: [[0, 0], [0.0158, 0.0301]]
                    accelerations: [[3.17, 6.02], [0.02, 0.01]]
            text/csv:
              schema: { type: string }
              example: |
                time,yumi_joint_1_l,yumi_joint_2_l,yumi_joint_7_l
                0,-1.5,-1.5,1.5
                0.06,-1.4961,-1.4925,1.4993
            application/vnd.ros.joint-trajectory+json:
              schema:
                oneOf:
                  - { $ref: '#/components/schemas/JointTrajectory' }
                  - { $ref: '#/components/schemas/JointTrajectorySet' }
              example:
                header: { stamp: { sec: 0, nanosec: 0 }, frame_id: '' }
                joint_names: [yumi_joint_1_l, yumi_joint_2_l]
                points:
                  - { positions: [-1.5, -1.5], velocities: [0, 0], accelerations: [3.17, 6.02], effort: [], time_from_start: { sec: 0, nanosec: 0 } }
                  - { positions: [-1.4999, -1.4998], velocities: [0.0158, 0.0301], accelerations: [0.02, 0.01], effort: [], time_from_start: { sec: 0, nanosec: 10000000 } }
            application/yaml:
              schema:
                description: >-
                  The same message(s) as YAML (after `#` comment lines saying the job, the rate and
                  the time scale): block mappings, flow sequences of numbers.
                oneOf:
                  - { $ref: '#/components/schemas/JointTrajectory' }
                  - { $ref: '#/components/schemas/JointTrajectorySet' }
              example:
                header: { stamp: { sec: 0, nanosec: 0 }, frame_id: '' }
                joint_names: [yumi_joint_1_l, yumi_joint_2_l]
                points:
                  - { positions: [-1.5, -1.5], velocities: [0.0, 0.0], accelerations: [3.17, 6.02], effort: [], time_from_start: { sec: 0, nanosec: 0 } }
            application/zip:
              schema: { type: string, contentMediaType: application/zip }
              example: "(binary: T_ROB_L.mod, T_ROB_R.mod)"
            application/vnd.signmotion.inspire+json:
              schema: { $ref: '#/components/schemas/InspireTargets' }
              example:
                format: signmotion.inspire/v1
                units: Inspire command units 0-1000, 1000 = open, 0 = closed
                rate: 100
                time_scale: 1
                actuators: [little, ring, middle, index, thumb_bend, thumb_rotation]
                times: [0, 0.01]
                left:
                  mapping:
                    - { actuator: little, joint: link4, at_0: -1.6, at_1000: 0 }
                    - { actuator: ring, joint: link3, at_0: -1.6, at_1000: 0 }
                    - { actuator: middle, joint: link2, at_0: -1.6, at_1000: 0 }
                    - { actuator: index, joint: link1, at_0: -1.6, at_1000: 0 }
                    - { actuator: thumb_bend, joint: link51, at_0: 0.4, at_1000: 0 }
                    - { actuator: thumb_rotation, joint: link5, at_0: -1, at_1000: 0.3 }
                  targets: [[1000, 1000, 1000, 1000, 1000, 769], [1000, 1000, 1000, 1000, 1000, 769]]
                right:
                  mapping:
                    - { actuator: little, joint: Link4, at_0: -1.6, at_1000: 0 }
                    - { actuator: ring, joint: Link3, at_0: -1.6, at_1000: 0 }
                    - { actuator: middle, joint: Link2, at_0: -1.6, at_1000: 0 }
                    - { actuator: index, joint: Link1, at_0: -1.6, at_1000: 0 }
                    - { actuator: thumb_bend, joint: Link51, at_0: 0.4, at_1000: 0 }
                    - { actuator: thumb_rotation, joint: Link5, at_0: -1, at_1000: 0.3 }
                  targets: [[1000, 1000, 1000, 1000, 1000, 769], [1000, 1000, 1000, 1000, 1000, 769]]
        '400': { $ref: '#/components/responses/BadRequest' }
        '404': { $ref: '#/components/responses/NotFound' }
        '406': { $ref: '#/components/responses/NotAcceptable' }
        '409':
          description: >-
            The job has not succeeded, or its trajectory cannot be written as asked (a path point
            outside a joint's limits, a RAPID target outside its limits in degrees).
          content:
            application/problem+json:
              schema: { $ref: '#/components/schemas/Problem' }

  /v1/signs:
    get:
      tags: [signs]
      summary: Browse and search the sign dictionary
      operationId: listSigns
      parameters:
        - name: q
          in: query
          description: Case-insensitive text searched in slug, gloss, meaning and tags (no control characters; a 400 otherwise).
          schema: { type: string, maxLength: 200, pattern: '^[^\x00-\x1f\x7f-\x9f]*$' }
        - name: language
          in: query
          description: Exact language (no control characters).
          schema: { type: string, maxLength: 200, pattern: '^[^\x00-\x1f\x7f-\x9f]*$' }
        - name: tag
          in: query
          description: One of the sign's tags (no control characters).
          schema: { type: string, maxLength: 200, pattern: '^[^\x00-\x1f\x7f-\x9f]*$' }
        - $ref: '#/components/parameters/limit'
        - $ref: '#/components/parameters/offset'
      responses:
        '200':
          description: A page of signs, by slug.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/SignPage' }
        '400': { $ref: '#/components/responses/BadRequest' }
    post:
      tags: [signs]
      summary: Add a sign
      operationId: createSign
      security: [{ bearer: [] }, { apiKey: [] }]
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: '#/components/schemas/NewSign' }
            examples:
              raise-right-hand:
                summary: A new entry of the dictionary.
                value:
                  slug: raise-right-hand
                  gloss: RAISE-RIGHT-HAND
                  language: ASL
                  meaning: an example entry; the right hand rises and comes back down
                  tags: [example, one-handed]
                  provenance: synthetic
                  description: The example demonstration of openapi.yaml.
                  demonstration: *demonstration-example
      responses:
        '201':
          description: Added.
          headers:
            Location: { $ref: '#/components/headers/Location' }
          content:
            application/json:
              schema: { $ref: '#/components/schemas/SignSummary' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '409': { $ref: '#/components/responses/Conflict' }
        '408': { $ref: '#/components/responses/RequestTimeout' }
        '413': { $ref: '#/components/responses/PayloadTooLarge' }
        '415': { $ref: '#/components/responses/UnsupportedMediaType' }
        '422': { $ref: '#/components/responses/Unprocessable' }

  /v1/signs/{slug}:
    get:
      tags: [signs]
      summary: A sign with its demonstration
      operationId: getSign
      parameters:
        - $ref: '#/components/parameters/slug'
      responses:
        '200':
          description: The sign.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Sign' }
        '404': { $ref: '#/components/responses/NotFound' }
    put:
      tags: [signs]
      summary: Add or replace a sign
      description: Replacing a sign drops its cached trajectories.
      operationId: putSign
      security: [{ bearer: [] }, { apiKey: [] }]
      parameters:
        - $ref: '#/components/parameters/slug'
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: '#/components/schemas/SignInput' }
            examples:
              raise-right-hand:
                summary: An entry for the slug of the path (a `slug` here, if given, must be the same).
                value:
                  gloss: RAISE-RIGHT-HAND
                  language: ASL
                  meaning: an example entry; the right hand rises and comes back down
                  tags: [example, one-handed]
                  provenance: synthetic
                  demonstration: *demonstration-example
      responses:
        '200':
          description: Replaced.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/SignSummary' }
        '201':
          description: Added.
          headers:
            Location: { $ref: '#/components/headers/Location' }
          content:
            application/json:
              schema: { $ref: '#/components/schemas/SignSummary' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '408': { $ref: '#/components/responses/RequestTimeout' }
        '413': { $ref: '#/components/responses/PayloadTooLarge' }
        '415': { $ref: '#/components/responses/UnsupportedMediaType' }
        '422': { $ref: '#/components/responses/Unprocessable' }
    delete:
      tags: [signs]
      summary: Remove a sign
      description: A removed built-in sign is not loaded again at the next start.
      operationId: deleteSign
      security: [{ bearer: [] }, { apiKey: [] }]
      parameters:
        - $ref: '#/components/parameters/slug'
      responses:
        '204': { description: Removed. }
        '401': { $ref: '#/components/responses/Unauthorized' }
        '403': { $ref: '#/components/responses/Forbidden' }
        '404': { $ref: '#/components/responses/NotFound' }

  /v1/signs/{slug}/trajectory:
    get:
      tags: [signs]
      summary: A sign's trajectory for a robot and method
      description: |
        Computed once, then served from the store. While it is being computed the answer is 202 with
        the job (follow it, then ask again). A computation that failed or was cancelled is started
        again by the next request. `Accept: text/csv` gives CSV.
      operationId: getSignTrajectory
      parameters:
        - $ref: '#/components/parameters/slug'
        - name: robot
          in: query
          schema: { $ref: '#/components/schemas/RobotId' }
        - name: method
          in: query
          schema: { $ref: '#/components/schemas/Method' }
      responses:
        '200':
          description: The result document, or CSV.
          headers:
            Content-Location:
              description: >-
                The trajectory route of the job that computed it (`/v1/jobs/{id}/trajectory`), where
                the same trajectory is served in the robot formats (`?format=`).
              schema: { type: string }
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Outcome' }
            text/csv:
              schema: { type: string }
        '202':
          description: Being computed.
          headers:
            Location: { $ref: '#/components/headers/Location' }
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Job' }
        '400': { $ref: '#/components/responses/BadRequest' }
        '404': { $ref: '#/components/responses/NotFound' }
        '406': { $ref: '#/components/responses/NotAcceptable' }
        '409': { $ref: '#/components/responses/Conflict' }
        '503': { $ref: '#/components/responses/Unavailable' }

  /v1/robots:
    get:
      tags: [robots]
      summary: The robots this build knows
      operationId: listRobots
      responses:
        '200':
          description: Robot summaries (without geometry).
          content:
            application/json:
              schema: { $ref: '#/components/schemas/RobotList' }

  /v1/robots/{id}:
    get:
      tags: [robots]
      summary: A robot with joints, limits and geometry for a 3D view
      operationId: getRobot
      parameters:
        - name: id
          in: path
          required: true
          schema: { type: string }
      responses:
        '200':
          description: The robot.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Robot' }
        '404': { $ref: '#/components/responses/NotFound' }

  /v1/robots/{id}/meshes:
    get:
      tags: [robots]
      summary: The robot's link meshes, simplified for a 3D view
      description: >
        Per link with a collision mesh, in the order of the robot's links: the mesh simplified for
        display by vertex clustering (one vertex, the mean, per occupied cube of side `cell` of a grid
        anchored at the link frame's origin; degenerate and repeated triangles dropped), in the link
        frame (the frame of the link poses), metres, vertices rounded to 0.1 mm. For drawing only:
        collisions are decided on the full meshes. Links without a mesh are absent (draw their
        primitives from `GET /v1/robots/{id}`). Computed on the first request, then served from
        memory; about 1.3 MB for the built-in robot (gzip when the client accepts it).
      operationId: getRobotMeshes
      parameters:
        - name: id
          in: path
          required: true
          schema: { type: string }
      responses:
        '200':
          description: The display meshes.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/RobotMeshes' }
        '404': { $ref: '#/components/responses/NotFound' }

  /healthz:
    get:
      tags: [operations]
      summary: Liveness
      operationId: healthz
      responses:
        '200':
          description: The process answers.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Health' }

  /readyz:
    get:
      tags: [operations]
      summary: Readiness (store reachable, workers running)
      operationId: readyz
      responses:
        '200':
          description: Ready.
          content:
            application/json:
              schema: { $ref: '#/components/schemas/Ready' }
        '503': { $ref: '#/components/responses/Unavailable' }

  /metrics:
    get:
      tags: [operations]
      summary: Prometheus metrics (text exposition format)
      description: |
        `signmotion_http_requests_total{method,route,status}`, `signmotion_http_request_duration_seconds`
        (histogram by route), `signmotion_queue_depth`, `signmotion_workers`, `signmotion_jobs{status}`,
        `signmotion_retarget_duration_seconds` (histogram by method and result).
      operationId: metrics
      responses:
        '200':
          description: Metrics.
          content:
            text/plain:
              schema: { type: string }

  /openapi.yaml:
    get:
      tags: [operations]
      summary: This document
      operationId: openapi
      responses:
        '200':
          description: OpenAPI 3.1.
          content:
            application/yaml:
              schema:
                type: object
                required: [openapi, info, paths]
                properties:
                  openapi: { type: string, const: 3.1.0 }

components:
  securitySchemes:
    bearer: { type: http, scheme: bearer }
    apiKey: { type: apiKey, in: header, name: X-API-Key }

  headers:
    Location:
      description: Where the created resource is.
      schema: { type: string }
    RetryAfter:
      description: Seconds to wait before retrying.
      schema: { type: integer }

  parameters:
    id:
      name: id
      in: path
      required: true
      schema: { type: string }
    slug:
      name: slug
      in: path
      required: true
      schema: { type: string, pattern: '^[a-z0-9][a-z0-9-]{0,63}$' }
    limit:
      name: limit
      in: query
      schema: { type: integer, minimum: 1, maximum: 100, default: 20 }
    offset:
      name: offset
      in: query
      schema: { type: integer, minimum: 0, maximum: 1000000000, default: 0 }

  responses:
    BadRequest:
      description: Malformed JSON (with line and column) or a bad query parameter or header.
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Unauthorized:
      description: Missing or wrong API key.
      headers:
        WWW-Authenticate: { schema: { type: string } }
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Forbidden:
      description: This instance has no API keys configured, so the dictionary is read-only.
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    NotOwner:
      description: Another API key created this resource; only that key may cancel or delete it.
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    NotFound:
      description: No such resource.
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    NotAcceptable:
      description: The Accept header allows none of the media types the route can produce (listed in the problem's detail).
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Conflict:
      description: >-
        The resource is not in a state that allows this (exists already, job not finished or
        failed, a demonstration in use by a job or a sign, a sign's cached trajectory).
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    RequestTimeout:
      description: >-
        The request body did not arrive within the configured time (`--request-timeout`); the
        connection is closed (`Connection: close`).
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    PayloadTooLarge:
      description: The body is larger than the configured limit.
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    UnsupportedMediaType:
      description: A Content-Type this endpoint cannot read.
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Unprocessable:
      description: Well-formed but invalid; `path` (and `frame`) say where.
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    QuotaExceeded:
      description: The API key has as many jobs queued or running as its quota allows (`--max-jobs-per-key`).
      headers:
        Retry-After: { $ref: '#/components/headers/RetryAfter' }
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }
    Unavailable:
      description: The job queue is full, the server is overloaded or shutting down.
      headers:
        Retry-After: { $ref: '#/components/headers/RetryAfter' }
      content:
        application/problem+json:
          schema: { $ref: '#/components/schemas/Problem' }

  schemas:
    Problem:
      type: object
      description: RFC 9457 problem document.
      required: [type, title, status, detail]
      properties:
        type: { type: string, description: 'urn:signmotion:problem:<name>' }
        title: { type: string }
        status: { type: integer }
        detail: { type: string }
        path: { type: string, description: 'Where in the body: a JSON path such as frames[3].left.wrist_quat.' }
        frame: { type: integer, description: Frame index, when the problem is in one frame. }
        line: { type: integer }
        column: { type: integer }

    Vec3:
      type: array
      items: { type: number }
      minItems: 3
      maxItems: 3
    Quat:
      type: array
      description: '[w, x, y, z]'
      items: { type: number }
      minItems: 4
      maxItems: 4

    Method:
      type: string
      enum: [dmp, pure-ik, position-scaling, affine]

    RobotId:
      type: string
      description: A robot this build knows (`GET /v1/robots`).
      enum: [yumi-inspire]
      default: yumi-inspire

    Demonstration:
      type: object
      description: Native demonstration format (see crates/core/src/demo/mod.rs). Metres, seconds.
      required: [frames]
      additionalProperties: false
      properties:
        format: { type: string, const: signmotion.demonstration/v1 }
        name: { type: string }
        frame: { type: string, enum: [torso, robot_base], default: torso }
        placement: { $ref: '#/components/schemas/Placement' }
        body:
          type: object
          additionalProperties: false
          properties:
            hand_length: { type: number }
            upper_arm_length: { type: number }
            forearm_length: { type: number }
        glove_calibration:
          type: object
          additionalProperties: false
          required: [min, max]
          properties:
            min: { type: array, items: { type: number } }
            max: { type: array, items: { type: number } }
        source: { type: string }
        frames:
          type: array
          description: At least two; at most `max_frames` (the upload's query parameter or the job's option, default 20000).
          minItems: 2
          items: { $ref: '#/components/schemas/Frame' }
        warnings: { type: array, items: { $ref: '#/components/schemas/Warning' } }
    Warning:
      type: object
      description: >-
        What was assumed or noticed in reading a demonstration (crates/core/src/demo/mod.rs): an
        estimate replaced by a documented default, an estimated length that wanders, frames filled in.
      additionalProperties: false
      required: [code, message]
      properties:
        code:
          type: string
          enum: [hand_offset_default, shoulder_fallback, upper_arm_wanders, hand_not_tracked, orientation_from_body, no_orientation]
        message: { type: string }
        path: { type: string, description: 'The field concerned, e.g. frames[*].right.elbow.' }
        frames:
          type: array
          description: First and last frame concerned (inclusive).
          items: { type: integer }
          minItems: 2
          maxItems: 2
    Placement:
      type: object
      additionalProperties: false
      required: [translation]
      properties:
        translation: { $ref: '#/components/schemas/Vec3' }
        rotation: { $ref: '#/components/schemas/Quat' }
    Frame:
      type: object
      additionalProperties: false
      required: [t, left, right]
      properties:
        t: { type: number }
        left: { $ref: '#/components/schemas/ArmSample' }
        right: { $ref: '#/components/schemas/ArmSample' }
    ArmSample:
      type: object
      additionalProperties: false
      required: [wrist, wrist_quat, elbow]
      properties:
        wrist: { $ref: '#/components/schemas/Vec3' }
        wrist_quat: { $ref: '#/components/schemas/Quat' }
        elbow: { $ref: '#/components/schemas/Vec3' }
        shoulder: { $ref: '#/components/schemas/Vec3' }
        glove: { type: array, items: { type: number } }
        hand:
          type: array
          description: Closure in [0, 1] of little, ring, middle, index, thumb bend, thumb rotation.
          items: { type: number }
          minItems: 6
          maxItems: 6

    Links:
      type: object
      additionalProperties: { type: string }

    DemonstrationSummary:
      type: object
      required: [id, frames, duration, created_at, links]
      properties:
        id: { type: string }
        name: { type: [string, 'null'] }
        source: { type: [string, 'null'] }
        frames: { type: integer }
        duration: { type: number, description: Seconds from the first to the last frame. }
        created_at: { type: string, format: date-time }
        warnings: { type: array, items: { $ref: '#/components/schemas/Warning' } }
        links: { $ref: '#/components/schemas/Links' }
    DemonstrationDocument:
      allOf:
        - $ref: '#/components/schemas/DemonstrationSummary'
        - type: object
          required: [demonstration]
          properties:
            demonstration: { $ref: '#/components/schemas/Demonstration' }
    DemonstrationPage:
      type: object
      required: [items, total, limit, offset]
      properties:
        items: { type: array, items: { $ref: '#/components/schemas/DemonstrationSummary' } }
        total: { type: integer }
        limit: { type: integer }
        offset: { type: integer }

    JobPage:
      type: object
      required: [items, total, limit, offset]
      properties:
        items: { type: array, items: { $ref: '#/components/schemas/Job' } }
        total: { type: integer }
        limit: { type: integer }
        offset: { type: integer }

    Options:
      type: object
      additionalProperties: false
      description: |
        Options of a run (crates/core/src/retarget.rs); every field has a default, and a request with a
        field the engine does not know, or a value outside its bounds, is rejected at submission (422,
        `path` naming the field, e.g. `options.joint.elbow`). The work the options allow, `points ×
        max_rounds × joint.dense_passes × joint.max_iterations` path-point iterations, must not exceed
        the service's ceiling (`--max-work`, default 20,000,000; the defaults ask for 180,000): a job
        asking for more is rejected at submission (422, `path` `options`), since fields each within
        their bounds may still multiply to hours.
      properties:
        method: { $ref: '#/components/schemas/Method' }
        points: { type: integer, minimum: 3, maximum: 5000, description: Path points the demonstration is resampled to (default 50). }
        max_rounds: { type: integer, minimum: 1, maximum: 100, description: Rounds of the three-step loop (default 10). }
        max_frames: { type: integer, minimum: 2, maximum: 1000000, description: Largest number of frames accepted (default 20000). }
        strict: { type: boolean, description: Refuse a demonstration whose estimates are ill conditioned instead of warning (default false). }
        safety_margin: { type: number, minimum: 0, exclusiveMaximum: 0.2, description: Safety margin of the collision potential in metres (default 0.01). }
        placement: { $ref: '#/components/schemas/Placement' }
        joint: { $ref: '#/components/schemas/JointOptions' }

    JointOptions:
      type: object
      additionalProperties: false
      description: |
        Weights and Levenberg-Marquardt settings of step 1 of `dmp` (the joint-trajectory solve). Weights
        are per unit of their residual (m or rad); only their ratios matter to the optimum.
      properties:
        wrist_position: { type: number, exclusiveMinimum: 0, maximum: 1e6, description: Wrist position, per metre (default 1). }
        wrist_orientation: { type: number, minimum: 0, maximum: 1e6, description: Wrist orientation, per radian (default 0.3). }
        elbow: { type: number, minimum: 0, maximum: 1e6, description: "Weight of the elbow term (elbow_term), default 0.03 (per unit of chord of the direction: a 0.3 rad error weighs as 9 mm of wrist; the wrist takes priority)." }
        elbow_term: { type: string, enum: [position, direction], description: "What the elbow term measures: direction (default), the wrist-to-elbow direction against the reference's (the human's, not its length), per unit of chord between the unit directions, about per radian; or position, the distance from the reference elbow, per metre." }
        relative_wrists: { type: number, minimum: 0, maximum: 1e6, description: "The left wrist relative to the right (the reference's LRW), per metre, tracked besides each wrist's position, so that where a wrist cannot reach its target the hands keep their relative placement (default 0.3; 0 turns it off)." }
        hand: { type: number, exclusiveMinimum: 0, maximum: 1e6, description: Hand joints to their targets, per radian (default 0.3). }
        smoothness: { type: number, exclusiveMinimum: 0, maximum: 1e6, description: 'Change between consecutive path points, per radian, at 50 path points (default 0.03: a 0.1 rad step weighs as 3 mm of wrist error); scaled by sqrt(n (n - 1) / (50 * 49)) at n points, so that the same demonstration gives the same motion at any number of points.' }
        limits: { type: number, exclusiveMinimum: 0, maximum: 1e6, description: Position-limit violation, per radian (default 10). }
        collision: { type: number, exclusiveMinimum: 0, maximum: 1e6, description: Collision potential, per metre inside the safety margin (default 10). }
        max_iterations: { type: integer, minimum: 1, maximum: 10000, description: Iteration cap of each LM pass (default 60). }
        cost_tolerance: { type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: A pass stops when an accepted step lowers the cost by less than this fraction (default 1e-3). }
        dense_passes: { type: integer, minimum: 1, maximum: 20, description: Solve / dense-check passes per round (default 6). }

    JobRequest:
      type: object
      additionalProperties: false
      description: Exactly one of `demonstration_id` (a stored demonstration) and `demonstration` (stored too).
      oneOf:
        - required: [demonstration_id]
        - required: [demonstration]
      properties:
        demonstration_id: { type: string }
        demonstration: { $ref: '#/components/schemas/Demonstration' }
        robot: { $ref: '#/components/schemas/RobotId' }
        method: { $ref: '#/components/schemas/Method' }
        options: { $ref: '#/components/schemas/Options' }

    Progress:
      type: object
      required: [round, stage, iteration, cost]
      properties:
        round: { type: integer }
        stage:
          type: string
          enum: [preprocess, learn_dmp, joint_trajectory, shift_starts_goals, optimise_starts_goals, check, timing, done]
        iteration: { type: integer }
        cost: { type: number }

    JobError:
      type: object
      required: [title, detail]
      properties:
        title: { type: string }
        detail: { type: string }
        path: { type: [string, 'null'] }
        frame: { type: [integer, 'null'] }

    Job:
      type: object
      required: [id, status, demonstration_id, robot, method, options, cancel_requested, attempts, created_at, links]
      properties:
        id: { type: string }
        status: { type: string, enum: [queued, running, succeeded, failed, cancelled] }
        demonstration_id: { type: string }
        robot: { type: string }
        method: { $ref: '#/components/schemas/Method' }
        options: { $ref: '#/components/schemas/Options' }
        progress:
          oneOf:
            - { $ref: '#/components/schemas/Progress' }
            - { type: 'null' }
        error:
          description: >-
            Why it failed; `title` is `Time budget exceeded` for a job stopped because a run took
            longer than the service's `--job-timeout` (default 900 s).
          oneOf:
            - { $ref: '#/components/schemas/JobError' }
            - { type: 'null' }
        outcome: { type: [string, 'null'], enum: [feasible, infeasible, null] }
        cancel_requested: { type: boolean }
        attempts: { type: integer, description: "Times a worker started it, less the runs a graceful shutdown stopped and re-queued (more than 1 after a crash)." }
        sign: { type: [string, 'null'], description: The sign whose trajectory this job computes. }
        created_at: { type: string, format: date-time }
        started_at: { type: [string, 'null'], format: date-time }
        finished_at: { type: [string, 'null'], format: date-time }
        warnings:
          type: array
          description: Its demonstration's warnings (also in every `status` event).
          items: { $ref: '#/components/schemas/Warning' }
        links: { $ref: '#/components/schemas/Links' }

    ArmTrajectories:
      type: object
      properties:
        lw: { type: array, items: { $ref: '#/components/schemas/Vec3' } }
        rw: { type: array, items: { $ref: '#/components/schemas/Vec3' } }
        le: { type: array, items: { $ref: '#/components/schemas/Vec3' } }
        re: { type: array, items: { $ref: '#/components/schemas/Vec3' } }
        lwo: { type: array, items: { $ref: '#/components/schemas/Quat' } }
        rwo: { type: array, items: { $ref: '#/components/schemas/Quat' } }

    Outcome:
      type: object
      description: The result document (`signmotion.result/v1`, crates/core/src/retarget.rs).
      required: [format, robot, method, status, joint_names, times, positions, feasibility, history, rounds_used]
      properties:
        format: { type: string, const: signmotion.result/v1 }
        robot: { type: string }
        method: { $ref: '#/components/schemas/Method' }
        status: { type: string, enum: [feasible, infeasible, cancelled] }
        joint_names: { type: array, items: { type: string } }
        times: { type: array, items: { type: number } }
        positions: { type: array, items: { type: array, items: { type: number } } }
        achieved: { $ref: '#/components/schemas/ArmTrajectories' }
        reference: { $ref: '#/components/schemas/ArmTrajectories' }
        human: { $ref: '#/components/schemas/ArmTrajectories' }
        feasibility:
          type: object
          required: [feasible, collision_free, within_position_limits, within_velocity_limits, min_distance]
          properties:
            feasible: { type: boolean }
            collision_free: { type: boolean }
            within_position_limits: { type: boolean }
            within_velocity_limits: { type: boolean }
            min_distance: { type: number }
            min_distance_pair: { type: array, items: { type: string } }
            min_distance_at: { type: number }
            colliding_segments: { type: integer }
            checked_configurations: { type: integer }
        similarity: {}
        history: { type: array, items: { type: object } }
        rounds_used: { type: integer }
        timings_ms: { type: object, additionalProperties: { type: number } }
        dmps: { type: array, items: { type: object } }
        warnings:
          type: array
          description: What the demonstration's reading assumed; absent when nothing was.
          items: { $ref: '#/components/schemas/Warning' }

    SignInput:
      type: object
      description: A dictionary entry (the format of assets/signs/*.json).
      additionalProperties: false
      required: [gloss, language, meaning, provenance, demonstration]
      properties:
        slug: { type: [string, 'null'], pattern: '^[a-z0-9][a-z0-9-]{0,63}$', description: 'Required in POST; in PUT it must match the path, and null or absent means the path''s.' }
        gloss: { type: string, minLength: 1, pattern: '^[^\x00-\x1f\x7f-\x9f]*[^\x00-\x20\x7f-\xa0\u1680\u2000-\u200a\u2028\u2029\u202f\u205f\u3000][^\x00-\x1f\x7f-\x9f]*$', maxLength: 64, description: 'One line, not blank (so are language, meaning, provenance).' }
        language: { type: string, minLength: 1, pattern: '^[^\x00-\x1f\x7f-\x9f]*[^\x00-\x20\x7f-\xa0\u1680\u2000-\u200a\u2028\u2029\u202f\u205f\u3000][^\x00-\x1f\x7f-\x9f]*$', maxLength: 32, description: 'e.g. ASL, DGS, CSL' }
        meaning: { type: string, minLength: 1, pattern: '^[^\x00-\x1f\x7f-\x9f]*[^\x00-\x20\x7f-\xa0\u1680\u2000-\u200a\u2028\u2029\u202f\u205f\u3000][^\x00-\x1f\x7f-\x9f]*$', maxLength: 1000 }
        tags:
          type: array
          items: { type: string, minLength: 1, maxLength: 64, pattern: '[^\x09-\x0d\x20\x85\xa0\u1680\u2000-\u200a\u2028\u2029\u202f\u205f\u3000]', description: Not blank. }
        provenance: { type: string, minLength: 1, pattern: '^[^\x00-\x1f\x7f-\x9f]*[^\x00-\x20\x7f-\xa0\u1680\u2000-\u200a\u2028\u2029\u202f\u205f\u3000][^\x00-\x1f\x7f-\x9f]*$', maxLength: 1000, description: 'synthetic (authored), mocap, video, ...' }
        description: { type: [string, 'null'], maxLength: 10000, pattern: '^[^\x00-\x08\x0b-\x1f\x7f-\x9f]*$', description: How it was made and what it simplifies (no control characters but line breaks and tabs; null is none). }
        demonstration: { $ref: '#/components/schemas/Demonstration' }
    NewSign:
      description: A dictionary entry to add (`POST`), its slug given.
      allOf:
        - $ref: '#/components/schemas/SignInput'
        - required: [slug]

    SignSummary:
      type: object
      required: [slug, gloss, language, meaning, tags, provenance, builtin, demonstration_id, created_at, updated_at, links]
      properties:
        slug: { type: string }
        gloss: { type: string }
        language: { type: string }
        meaning: { type: string }
        tags: { type: array, items: { type: string } }
        provenance: { type: string }
        description: { type: [string, 'null'] }
        builtin: { type: boolean, description: Shipped with the service. }
        demonstration_id: { type: string }
        created_at: { type: string, format: date-time }
        updated_at: { type: string, format: date-time }
        links: { $ref: '#/components/schemas/Links' }
    Sign:
      allOf:
        - $ref: '#/components/schemas/SignSummary'
        - type: object
          required: [demonstration]
          properties:
            demonstration: { $ref: '#/components/schemas/Demonstration' }
    SignPage:
      type: object
      required: [items, total, limit, offset]
      properties:
        items: { type: array, items: { $ref: '#/components/schemas/SignSummary' } }
        total: { type: integer }
        limit: { type: integer }
        offset: { type: integer }

    Joint:
      type: object
      required: [name, lower, upper, velocity]
      properties:
        name: { type: string }
        lower: { type: number, description: rad }
        upper: { type: number, description: rad }
        velocity: { type: number, description: rad/s }
    RobotSummary:
      type: object
      required: [id, dof, joints]
      properties:
        id: { type: string }
        dof: { type: integer }
        joints: { type: array, items: { $ref: '#/components/schemas/Joint' } }
        home: { type: array, items: { type: number } }
        links: { $ref: '#/components/schemas/Links' }
    Robot:
      allOf:
        - $ref: '#/components/schemas/RobotSummary'
        - type: object
          required: [geometry]
          properties:
            geometry:
              type: object
              description: The robot model's view (links as primitives, joints, limits) for a 3D page.
    RobotMeshes:
      type: object
      required: [robot, cell, links]
      properties:
        robot: { type: string, description: The robot's id. }
        cell: { type: number, description: 'Side (m) of the clustering grid''s cubes; no vertex moved further than its diagonal.' }
        links:
          type: array
          items:
            type: object
            required: [link, source_triangles, vertices, triangles]
            properties:
              link: { type: string, description: The link's name, as in the robot's geometry. }
              source_triangles: { type: integer, description: Triangles of the collision mesh it was simplified from. }
              vertices:
                type: array
                description: '[x0, y0, z0, x1, ...] in the link frame (m).'
                items: { type: number }
              triangles:
                type: array
                description: '[i0, j0, k0, i1, ...]: vertex indices, three per triangle, in the source mesh''s winding (STL: counter-clockwise seen from outside).'
                items: { type: integer, minimum: 0 }
    RobotList:
      type: object
      required: [items, total]
      properties:
        items: { type: array, items: { $ref: '#/components/schemas/RobotSummary' } }
        total: { type: integer }

    Health:
      type: object
      required: [status]
      properties:
        status: { type: string, const: ok }
    Ready:
      type: object
      required: [status, workers]
      properties:
        status: { type: string, const: ready }
        workers: { type: integer }

    SampledTrajectory:
      type: object
      description: The trajectory sampled for a controller (`?format=json&rate=`).
      required: [format, robot, joint_names, rate, time_scale, acceleration_limited, shape_preserving, knot_times, times, positions, velocities, accelerations]
      properties:
        format: { type: string, const: signmotion.sampled/v1 }
        robot: { type: string }
        interpolation: { type: string }
        joint_names: { type: array, items: { type: string } }
        rate: { type: number, description: Hz }
        time_scale: { type: number, minimum: 1, description: 'Uniform slow-down to the limits (1: none).' }
        acceleration_limited: { type: boolean, description: Whether acceleration limits were enforced (the robot model has none). }
        shape_preserving: { type: array, items: { type: string }, description: Joints interpolated by PCHIP (C1) because their spline left a position limit. }
        knot_times: { type: array, items: { type: number }, description: The path points' retimed times (s). }
        times: { type: array, items: { type: number }, description: Sample times from 0 (s), strictly increasing. }
        positions: { type: array, items: { type: array, items: { type: number } }, description: rad }
        velocities: { type: array, items: { type: array, items: { type: number } }, description: rad/s }
        accelerations: { type: array, items: { type: array, items: { type: number } }, description: rad/s² }
    RosTime:
      type: object
      required: [sec, nanosec]
      properties:
        sec: { type: integer }
        nanosec: { type: integer, minimum: 0, maximum: 999999999 }
    JointTrajectoryPoint:
      type: object
      required: [positions, velocities, accelerations, effort, time_from_start]
      properties:
        positions: { type: array, items: { type: number } }
        velocities: { type: array, items: { type: number } }
        accelerations: { type: array, items: { type: number } }
        effort: { type: array, items: { type: number } }
        time_from_start: { $ref: '#/components/schemas/RosTime' }
    JointTrajectory:
      type: object
      description: ROS 2 trajectory_msgs/msg/JointTrajectory.
      required: [header, joint_names, points]
      properties:
        header:
          type: object
          required: [stamp, frame_id]
          properties:
            stamp: { $ref: '#/components/schemas/RosTime' }
            frame_id: { type: string }
        joint_names: { type: array, items: { type: string } }
        points: { type: array, items: { $ref: '#/components/schemas/JointTrajectoryPoint' } }
    JointTrajectorySet:
      type: object
      description: One JointTrajectory per arm and per hand (`group=split`).
      required: [left_arm, right_arm, left_hand, right_hand]
      additionalProperties: false
      properties:
        left_arm: { $ref: '#/components/schemas/JointTrajectory' }
        right_arm: { $ref: '#/components/schemas/JointTrajectory' }
        left_hand: { $ref: '#/components/schemas/JointTrajectory' }
        right_hand: { $ref: '#/components/schemas/JointTrajectory' }
    InspireHand:
      type: object
      required: [mapping, targets]
      properties:
        mapping:
          type: array
          items:
            type: object
            required: [actuator, joint, at_0, at_1000]
            properties:
              actuator: { type: string }
              joint: { type: string }
              at_0: { type: number, description: Joint position (rad) at command 0 (closed). }
              at_1000: { type: number, description: Joint position (rad) at command 1000 (open). }
        targets:
          type: array
          items: { type: array, items: { type: integer, minimum: 0, maximum: 1000 }, minItems: 6, maxItems: 6 }
    InspireTargets:
      type: object
      required: [format, units, rate, time_scale, actuators, times, left, right]
      properties:
        format: { type: string, const: signmotion.inspire/v1 }
        units: { type: string }
        rate: { type: number }
        time_scale: { type: number, minimum: 1 }
        actuators: { type: array, items: { type: string } }
        times: { type: array, items: { type: number } }
        left: { $ref: '#/components/schemas/InspireHand' }
        right: { $ref: '#/components/schemas/InspireHand' }
