// Unit tests of the page's forward kinematics of a served robot model (static/js/kinematics.js).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { checkAgainst, makeFk, robotModel } from '../../static/js/kinematics.js';

const S = Math.SQRT1_2;
// world -> (fixed, 0.1 up) -> base -> (revolute z at x=1) -> arm -> (revolute, coupled x2 + 0.1) -> tip
const model = {
  base_link: 'base',
  actuated: [{ name: 'j1' }],
  links: [{ name: 'world' }, { name: 'base' }, { name: 'arm' }, { name: 'tip' }],
  joints: [
    { name: 'fix', type: 'fixed', parent: 'world', child: 'base', origin: [0, 0, 0.1, 1, 0, 0, 0], axis: [0, 0, 1] },
    { name: 'j1', type: 'revolute', parent: 'base', child: 'arm', origin: [1, 0, 0, 1, 0, 0, 0], axis: [0, 0, 1], variable: 0 },
    { name: 'j2', type: 'revolute', parent: 'arm', child: 'tip', origin: [1, 0, 0, 1, 0, 0, 0], axis: [0, 0, 1], variable: 0, multiplier: 2, offset: 0.1 },
  ],
};

const close = (a, b, tol = 1e-12) => a.every((v, i) => Math.abs(v - b[i]) < tol);

test('poses are relative to the base link, joints turn about their axes, couplings apply', () => {
  const fk = makeFk(model);
  const [world, base, arm, tip] = fk([Math.PI / 2], ['j1']);
  assert.ok(close(world, [0, 0, -0.1, 1, 0, 0, 0]), `world ${world}`);
  assert.ok(close(base, [0, 0, 0, 1, 0, 0, 0]));
  assert.ok(close(arm, [1, 0, 0, S, 0, 0, S]), `arm ${arm}`);
  // tip: origin 1 along the arm's x (now the base's y); turned by pi/2 + 2 * pi/2 + 0.1.
  const a = Math.PI / 2 + Math.PI + 0.1;
  assert.ok(close(tip, [1, 1, 0, Math.cos(a / 2), 0, 0, Math.sin(a / 2)]), `tip ${tip}`);
});

test('a model missing what forward kinematics needs gives no posing function', () => {
  assert.equal(makeFk(null), null);
  assert.equal(makeFk({ links: [{ name: 'a' }], joints: [{ parent: 'a', child: 'b', origin: [0, 0, 0, 1, 0, 0, 0] }] }), null);
  assert.equal(robotModel({ view: model }), model);
  assert.equal(robotModel({ id: 'x' }), null);
});

test('the check against the server measures the distance from its points to the nearest link origin', () => {
  const fk = makeFk(model);
  const poses = [fk([0], ['j1'])];
  assert.ok(Math.abs(checkAgainst(poses, { lw: [[2, 0, 0]] })) < 1e-12);
  assert.ok(Math.abs(checkAgainst(poses, { lw: [[2, 0.5, 0]], re: [[1, 0, 0]] }) - 0.5) < 1e-12);
  assert.ok(Number.isNaN(checkAgainst(poses, {})));
});
