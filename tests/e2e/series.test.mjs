// Unit tests of the page's pure data transforms (static/js/series.js), in node: no browser needed.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import {
  continuousQuats,
  familyComponents,
  jointGroups,
  jointLimits,
  minMax,
  normalisedTime,
  outcomeCsv,
  resample,
  similarityGroups,
  sub,
} from '../../static/js/series.js';

test('normalised time runs from 0 to 1 over the path points', () => {
  assert.deepEqual(normalisedTime(5), [0, 0.25, 0.5, 0.75, 1]);
  assert.deepEqual(normalisedTime(1), [0]);
  assert.deepEqual(normalisedTime(0), []);
});

test('min-max normalisation maps to [0, 1]; a still axis maps to 0 as in the metrics', () => {
  assert.deepEqual(minMax([2, 4, 3]), [0, 1, 0.5]);
  assert.deepEqual(minMax([1, 1 + 1e-9, 1]), [0, 0, 0]);
});

test('relative trajectories are point-by-point differences (paper Eq. 3)', () => {
  assert.deepEqual(sub([[1, 2, 3], [4, 5, 6]], [[1, 1, 1], [2, 2, 2]]), [[0, 1, 2], [2, 3, 4]]);
});

test('quaternions are made sign-continuous', () => {
  const q = continuousQuats([[1, 0, 0, 0], [-0.9, -0.1, 0, 0], [0.8, 0.2, 0, 0]]);
  assert.deepEqual(q, [[1, 0, 0, 0], [0.9, 0.1, -0, -0], [0.8, 0.2, 0, 0]]);
});

test('absolute families are normalised per axis, relative ones are not', () => {
  const arms = { lw: [[0, 0, 1], [1, 2, 1]], rw: [[0, 0, 0], [0, 1, 0]], le: [], re: [], lwo: [], rwo: [] };
  assert.deepEqual(familyComponents('LW', arms), [[0, 1], [0, 1], [0, 0]]);
  assert.deepEqual(familyComponents('LRW', arms), [[0, 1], [0, 1], [1, 1]]);
  assert.deepEqual(familyComponents('LE', arms), []);
});

test('resampling interpolates linearly and holds the ends', () => {
  assert.deepEqual(resample([0, 1], [0, 10], [0, 0.25, 1]), [0, 2.5, 10]);
  assert.deepEqual(resample([0, 0.5, 1], [0, 10, 0], [0.75]), [5]);
});

test('CSV: time, then one column per joint', () => {
  const csv = outcomeCsv({ joint_names: ['a', 'b'], times: [0, 0.5], positions: [[1, 2], [3, 4]] });
  assert.equal(csv, 'time,a,b\n0,1,2\n0.5,3,4\n');
});

test('joint groups follow the robot order: left arm 7, right arm 7, left hand 6, right hand 6', () => {
  const g = jointGroups(Array.from({ length: 26 }, (_, i) => `j${i}`));
  assert.deepEqual(g.map((x) => x.idx.length), [7, 7, 6, 6]);
  assert.equal(g[2].idx[0], 14);
  assert.deepEqual(jointGroups(['a', 'b']).map((x) => x.idx), [[0, 1]]);
});

test('joint limits are read from the robot document', () => {
  assert.deepEqual(jointLimits({ joints: [{ name: 'a', lower: -1, upper: 2 }, { name: 'b' }] }), { a: [-1, 2] });
  assert.deepEqual(jointLimits({ joint_names: ['a'], lower: [-3], upper: [3] }), { a: [-3, 3] });
  assert.deepEqual(jointLimits(null), {});
});

test('the similarity block is grouped as the metrics write it', () => {
  const g = similarityGroups({
    frechet: { lw: 0.1, lrw: 0.02, lwo_euler: 0.5 },
    tracking: { wrist_position_mean: 0.01 },
    extra: 3,
  });
  assert.deepEqual(g.map((x) => x.key), ['frechet', 'tracking', 'other']);
  assert.deepEqual(g[0].rows, [['LW', 0.1], ['LRW', 0.02], ['LWO euler', 0.5]]);
  assert.deepEqual(g[2].rows, [['extra', 3]]);
  assert.deepEqual(similarityGroups(undefined), []);
});
