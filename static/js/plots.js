// The plots: human demonstration against one or two robot results, time normalised (uPlot).

import uPlot from '../vendor/uplot/uPlot.esm.js';
import { AXES, FAMILIES, familyComponents, jointGroups, normalisedTime, resample } from './series.js';

/** Axis colours from the Okabe-Ito palette (told apart with the common colour-vision deficiencies). */
export const AXIS_COLOURS = { x: '#E69F00', y: '#0072B2', z: '#CC79A7', w: '#555555' };
/** Joint plots: method A and B (Okabe-Ito blue and vermillion). */
const METHOD_COLOURS = { a: '#0072B2', b: '#D55E00' };
/** How each source is drawn: the human dashed, method A solid, method B dotted. */
const SOURCES = {
  human: { label: 'human', dash: [6, 4], width: 1.5 },
  a: { label: 'A', dash: undefined, width: 2 },
  b: { label: 'B', dash: [2, 3], width: 2 },
};
/** The trajectory families spelled out (series.js FAMILIES keys). */
export const FAMILY_TITLES = {
  LW: 'LW — left wrist position, normalised',
  RW: 'RW — right wrist position, normalised',
  LE: 'LE — left elbow position, normalised',
  RE: 'RE — right elbow position, normalised',
  LRW: 'LRW — left wrist relative to right wrist',
  LEW: 'LEW — left elbow relative to left wrist',
  REW: 'REW — right elbow relative to right wrist',
  LWO: 'LWO — left wrist orientation',
  RWO: 'RWO — right wrist orientation',
};
/** The y axis of each family kind, with its unit. */
const Y_LABELS = {
  absolute: 'position (0–1)',
  relative: 'offset (m)',
  orientation: 'quaternion (unitless)',
};
const X_NORMALISED = 'normalised time (0 = start, 1 = end)';
const AXIS_FONT = '11px system-ui, "DejaVu Sans", sans-serif';

const SVG_NS = 'http://www.w3.org/2000/svg';
/** A short line swatch drawn as the series is: colour, width and dash. */
function lineSwatch(colour, width, dash) {
  const svg = document.createElementNS(SVG_NS, 'svg');
  svg.setAttribute('width', '26');
  svg.setAttribute('height', '10');
  svg.setAttribute('aria-hidden', 'true');
  const line = document.createElementNS(SVG_NS, 'line');
  for (const [k, v] of Object.entries({ x1: 1, y1: 5, x2: 25, y2: 5, stroke: colour, 'stroke-width': width })) line.setAttribute(k, String(v));
  if (dash) line.setAttribute('stroke-dasharray', dash.join(' '));
  svg.append(line);
  return svg;
}

/**
 * The chart's key under it: `items` [{swatch: [colour, width, dash], text, attrs}], groups split by
 * {sep: true}. Replaces uPlot's legend (which listed every series, the x value included).
 */
function addKey(box, items) {
  const key = document.createElement('div');
  key.className = 'plot-key';
  for (const it of items) {
    if (it.sep) {
      const s = document.createElement('span');
      s.className = 'sep';
      key.append(s);
      continue;
    }
    const span = document.createElement('span');
    for (const [k, v] of Object.entries(it.attrs || {})) span.dataset[k] = v;
    span.append(lineSwatch(...it.swatch), it.text);
    key.append(span);
  }
  box.append(key);
  return key;
}

/** The key of a human-against-robot chart: who by line style, which axis by colour. */
function sourceAxisKey(box, sources, axes) {
  const items = sources.map((src) => ({
    swatch: ['#333', SOURCES[src.key].width, SOURCES[src.key].dash],
    text: src.key === 'human' ? 'human (dashed)' : `robot ${src.label} (${src.key === 'a' ? 'solid' : 'dotted'})`,
    attrs: { source: src.key },
  }));
  items.push({ sep: true });
  for (const ax of axes) items.push({ swatch: [AXIS_COLOURS[ax], 3, undefined], text: ax, attrs: { axis: ax } });
  return addKey(box, items);
}
const SYNC = uPlot.sync('signmotion');

/** The uPlot instances alive per container, so that a redraw destroys them and a resize fits them. */
const registry = new Map();

function clear(container) {
  for (const u of registry.get(container) || []) u.destroy();
  registry.set(container, []);
  container.replaceChildren();
}

function keep(container, u) {
  registry.get(container).push(u);
}

function chartWidth(container) {
  return Math.max(220, Math.floor(container.clientWidth) - 8);
}

/** Where the 3D view is, in normalised time (null: nowhere); drawn as a vertical line on every plot. */
let playhead = null;

/** Draws the playhead; `toX` maps the normalised time to the chart's x value. */
const playheadAt = (toX) => ({
  hooks: {
    draw: (u) => {
      if (playhead === null) return;
      const x = u.valToPos(toX(playhead), 'x', true);
      const { top, height } = u.bbox;
      const ctx = u.ctx;
      ctx.save();
      ctx.strokeStyle = '#e0245e';
      ctx.lineWidth = 1.5 * (window.devicePixelRatio || 1);
      ctx.beginPath();
      ctx.moveTo(x, top);
      ctx.lineTo(x, top + height);
      ctx.stroke();
      ctx.restore();
    },
  },
});
const playheadPlugin = playheadAt((s) => s);

let playheadPending = false;
/** Moves the playhead to normalised time `s` (redraws at most once per animation frame). */
export function setPlayhead(s) {
  playhead = s;
  if (playheadPending) return;
  playheadPending = true;
  requestAnimationFrame(() => {
    playheadPending = false;
    for (const u of [...registry.values()].flat()) if (u.root.isConnected && u.playhead) u.redraw(false, false);
  });
}

function makeChart(container, title, xs, series, height, yLabel, extraOpts = {}) {
  const box = document.createElement('figure');
  box.className = 'chart';
  container.appendChild(box);
  const opts = {
    title,
    width: chartWidth(box),
    height,
    cursor: { sync: { key: SYNC.key }, drag: { x: false, y: false } },
    scales: { x: { time: false, range: [0, 1] } },
    axes: [
      { size: 28, values: (u, v) => v.map((x) => x.toFixed(1)), label: X_NORMALISED, labelSize: 16, labelFont: AXIS_FONT },
      { size: 48, values: (u, v) => v.map((x) => fmt(x)), label: yLabel, labelSize: 16, labelFont: AXIS_FONT },
    ],
    legend: { show: false },
    series: [{ label: 's', value: (u, v) => (v == null ? '–' : v.toFixed(3)) }, ...series.map((s) => s.opts)],
    plugins: [playheadPlugin],
    ...extraOpts,
  };
  const u = new uPlot(opts, [xs, ...series.map((s) => s.data)], box);
  u.playhead = true;
  SYNC.sub(u);
  keep(container, u);
  box.dataset.points = String(xs.length);
  box.dataset.series = String(series.length);
  box.dataset.xLabel = X_NORMALISED;
  box.dataset.yLabel = yLabel;
  return u;
}

function fmt(v) {
  const a = Math.abs(v);
  if (a !== 0 && (a < 0.01 || a >= 1000)) return v.toExponential(1);
  return v.toFixed(2);
}

/**
 * Draws the nine trajectory families (LW RW LE RE absolute normalised, LRW LEW REW relative,
 * LWO RWO orientation) for the human and up to two results.
 * `results`: [{key: 'a'|'b', label, outcome}].
 */
export function drawTrajectories(container, results) {
  clear(container);
  const main = results[0].outcome;
  const grid = normalisedTime(main.times.length);
  for (const name of Object.keys(FAMILIES)) {
    const fam = FAMILIES[name];
    const axes = AXES[fam.kind];
    const series = [];
    const sources = [{ key: 'human', label: 'human', arms: main.human }];
    for (const r of results) sources.push({ key: r.key, label: r.label, arms: r.outcome.achieved });
    const drawn = [];
    for (const src of sources) {
      const comps = familyComponents(name, src.arms);
      if (!comps.length) continue;
      drawn.push(src);
      const ts = normalisedTime(comps[0].length);
      comps.forEach((values, k) => {
        const data = ts.length === grid.length ? values : resample(ts, values, grid);
        series.push({
          data,
          opts: {
            label: `${src.label} ${axes[k]}`,
            stroke: AXIS_COLOURS[axes[k]],
            dash: SOURCES[src.key].dash,
            width: SOURCES[src.key].width,
            value: (u, v) => (v == null ? '–' : v.toFixed(3)),
          },
        });
      });
    }
    const chart = makeChart(container, FAMILY_TITLES[name] || name, grid, series, 210, Y_LABELS[fam.kind]);
    chart.root.parentElement.dataset.family = name;
    sourceAxisKey(chart.root.parentElement, drawn, axes);
  }
}

/**
 * Draws the joint trajectories of one group, one small chart per joint with its limits as dashed
 * horizontal lines. `limits`: name -> [lower, upper].
 */
export function drawJoints(container, results, limits, groupId) {
  clear(container);
  const main = results[0].outcome;
  const groups = jointGroups(main.joint_names);
  const group = groups.find((g) => g.id === groupId) || groups[0];
  const grid = normalisedTime(main.times.length);
  for (const j of group.idx) {
    const name = main.joint_names[j];
    const series = [];
    results.forEach((r) => {
      const jIdx = r.outcome.joint_names.indexOf(name);
      if (jIdx < 0) return;
      const values = r.outcome.positions.map((row) => row[jIdx]);
      const ts = normalisedTime(values.length);
      series.push({
        data: ts.length === grid.length ? values : resample(ts, values, grid),
        opts: {
          label: r.label,
          stroke: METHOD_COLOURS[r.key] || METHOD_COLOURS.a,
          dash: SOURCES[r.key].dash,
          width: 2,
          value: (u, v) => (v == null ? '–' : `${v.toFixed(3)} rad`),
        },
      });
    });
    const lim = limits[name];
    if (lim) {
      for (const [k, v] of [
        ['lower', lim[0]],
        ['upper', lim[1]],
      ]) {
        series.push({
          data: grid.map(() => v),
          opts: { label: k, stroke: '#555', dash: [4, 4], width: 1, value: () => v.toFixed(3) },
        });
      }
    }
    const chart = makeChart(container, name, grid, series, 180, 'angle (rad)');
    chart.root.parentElement.dataset.joint = name;
    const items = results
      .filter((r) => r.outcome.joint_names.includes(name))
      .map((r) => ({ swatch: [METHOD_COLOURS[r.key] || METHOD_COLOURS.a, 2, SOURCES[r.key].dash], text: `robot ${r.label}`, attrs: { source: r.key } }));
    if (lim) items.push({ swatch: ['#555', 1, [4, 4]], text: `limits ${lim[0].toFixed(2)} … ${lim[1].toFixed(2)} rad`, attrs: { limits: 'true' } });
    addKey(chart.root.parentElement, items);
  }
  return groups;
}

/** Refits every chart to its box (after a window resize). */
export function fitAll() {
  for (const u of [...registry.values()].flat()) {
    const box = u.root.parentElement;
    u.setSize({ width: chartWidth(box), height: u.height });
  }
}

/** The raw demonstration: wrist and elbow positions against its own time (s), in its own frame. */
export function drawDemonstration(container, demo) {
  clear(container);
  const frames = demo?.frames || [];
  if (frames.length < 2) {
    container.textContent = 'The demonstration has no frames to show.';
    return;
  }
  const ts = frames.map((f) => f.t);
  const series = [];
  for (const side of ['left', 'right']) {
    for (const [part, dash] of [
      ['wrist', undefined],
      ['elbow', [4, 3]],
    ]) {
      ['x', 'y', 'z'].forEach((ax, k) => {
        series.push({
          data: frames.map((f) => f[side]?.[part]?.[k] ?? null),
          opts: {
            label: `${side[0].toUpperCase()}${part[0].toUpperCase()} ${ax}`,
            stroke: AXIS_COLOURS[ax],
            dash,
            width: side === 'left' ? 2 : 1,
            points: { show: false },
            value: (u, v) => (v == null ? '–' : `${v.toFixed(3)} m`),
          },
        });
      });
    }
  }
  const box = document.createElement('figure');
  box.className = 'chart';
  container.appendChild(box);
  const u = new uPlot(
    {
      title: `The demonstration: wrist and elbow positions (${demo.frame || 'torso'} frame)`,
      width: chartWidth(box),
      height: 170,
      scales: { x: { time: false } },
      axes: [
        { size: 28, label: 'time (s)', labelSize: 16, labelFont: AXIS_FONT },
        { size: 48, label: 'position (m)', labelSize: 16, labelFont: AXIS_FONT },
      ],
      legend: { show: false },
      series: [{ label: 't (s)' }, ...series.map((s) => s.opts)],
      // The result's path points are the demonstration resampled uniformly from its first to its
      // last frame time, so normalised time s is at t0 + s (t1 - t0) here.
      plugins: [playheadAt((s) => ts[0] + s * (ts[ts.length - 1] - ts[0]))],
    },
    [ts, ...series.map((s) => s.data)],
    box,
  );
  u.playhead = true;
  keep(container, u);
  box.dataset.xLabel = 'time (s)';
  box.dataset.yLabel = 'position (m)';
  addKey(box, [
    { swatch: ['#333', 2, undefined], text: 'left (thick)', attrs: { side: 'left' } },
    { swatch: ['#333', 1, undefined], text: 'right (thin)', attrs: { side: 'right' } },
    { sep: true },
    { swatch: ['#333', 1.5, undefined], text: 'wrist (solid)', attrs: { part: 'wrist' } },
    { swatch: ['#333', 1.5, [4, 3]], text: 'elbow (dashed)', attrs: { part: 'elbow' } },
    { sep: true },
    ...['x', 'y', 'z'].map((ax) => ({ swatch: [AXIS_COLOURS[ax], 3, undefined], text: ax, attrs: { axis: ax } })),
  ]);
}
