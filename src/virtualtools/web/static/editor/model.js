// The level editor's model: a level is its JSON document (the format of docs/level-format.md)
// and the text it was read from. Nothing here touches the page. Geometry is y up; a polygon
// the engine accepts is simple, convex and clockwise, so drawing keeps every polygon that way
// (or splits a concave outline into a compound of convex pieces).
'use strict';

const VTModel = (() => {
  const WORLD = 600;
  const TOOL_BOX = 90; // the original game's tools fit a 90 x 90 box around the placement point

  // ----- text: the file's own layout ------------------------------------------------------
  // The layout Python's json.dumps wrote the file in (world/level.py _text_format): an indent,
  // or one line with ", "/": " or ","/":" separators; what follows the last brace; ASCII only.
  function textFormat(text) {
    const body = text.replace(/\s+$/, '');
    const m = /^\{\n( +)\S/.exec(body);
    const ascii = /^[\x00-\x7f]*$/.test(text);
    const end = text.slice(body.length);
    if (m) return { indent: m[1].length, item: ',', key: ': ', end, ascii };
    const compact = !text.includes('": ') && !text.includes('", "');
    return { indent: null, item: compact ? ',' : ', ', key: compact ? ':' : ': ', end, ascii };
  }

  // A number as Python's json writes a float or int: exponents with a sign and two digits.
  function number(v) {
    if (!Number.isFinite(v)) throw new Error(`not a finite number: ${v}`);
    const s = String(v);
    return s.replace(/e([+-])(\d)$/, 'e$10$2').replace(/e(\d)/, 'e+$1');
  }

  function string(s, ascii) {
    const out = JSON.stringify(s);
    return ascii ? out.replace(/[\u007f-\uffff]/g, (c) => `\\u${c.charCodeAt(0).toString(16).padStart(4, '0')}`) : out;
  }

  // How each number was written where it was read ("0.0", "1e-05"): container -> key -> text,
  // so a number an edit did not touch is written back as it was.
  const lexemes = new WeakMap();

  // JSON.parse that remembers each number's text (parse errors: JSON.parse's own message).
  function parse(text) {
    const doc = JSON.parse(text);
    let i = 0;
    const ws = () => {
      while (i < text.length && ' \t\n\r'.includes(text[i])) i++;
    };
    const str = () => {
      const start = i++;
      while (text[i] !== '"') i += text[i] === '\\' ? 2 : 1;
      i++;
      return JSON.parse(text.slice(start, i));
    };
    const value = (owner, key, v) => {
      ws();
      const c = text[i];
      if (c === '{') {
        i++;
        ws();
        if (text[i] === '}') return i++;
        for (;;) {
          ws();
          const k = str();
          ws();
          i++; // :
          value(v, k, v[k]);
          ws();
          if (text[i++] === '}') return;
        }
      } else if (c === '[') {
        i++;
        ws();
        if (text[i] === ']') return i++;
        for (let n = 0; ; n++) {
          value(v, n, v[n]);
          ws();
          if (text[i++] === ']') return;
        }
      } else if (c === '"') {
        str();
      } else {
        const m = /^-?\d+(\.\d+)?([eE][+-]?\d+)?|^true|^false|^null/.exec(text.slice(i, i + 64));
        i += m[0].length;
        if (typeof v === 'number') {
          if (!lexemes.has(owner)) lexemes.set(owner, new Map());
          lexemes.get(owner).set(key, m[0]);
        }
      }
    };
    value(null, null, doc);
    return doc;
  }

  // The document as JSON text in ``fmt`` (textFormat's), as json.dumps would write it.
  function serialize(doc, fmt) {
    const f = fmt || { indent: 1, item: ',', key: ': ', end: '', ascii: true };
    const write = (v, depth, owner, key) => {
      if (v === null) return 'null';
      if (typeof v === 'number') {
        const lex = owner && lexemes.has(owner) ? lexemes.get(owner).get(key) : undefined;
        return lex !== undefined && Number(lex) === v ? lex : number(v);
      }
      if (typeof v === 'boolean') return v ? 'true' : 'false';
      if (typeof v === 'string') return string(v, f.ascii);
      const isArray = Array.isArray(v);
      const items = isArray
        ? v.map((x, k) => write(x, depth + 1, v, k))
        : Object.keys(v).map((k) => `${string(k, f.ascii)}${f.key}${write(v[k], depth + 1, v, k)}`);
      const [open, close] = isArray ? ['[', ']'] : ['{', '}'];
      if (!items.length) return open + close;
      if (f.indent === null) return open + items.join(f.item) + close;
      const pad = '\n' + ' '.repeat(f.indent * (depth + 1));
      return open + pad + items.join(f.item + pad) + '\n' + ' '.repeat(f.indent * depth) + close;
    };
    return write(doc, 0) + f.end;
  }

  // ----- a new level -------------------------------------------------------------------------
  function wall(vertices) {
    return { type: 'Poly', color: 'black', density: 0, vertices };
  }

  function newLevel() {
    return {
      world: {
        dims: [600, 600],
        bts: 0.01,
        gravity: 200,
        defaults: { density: 1, friction: 0.5, elasticity: 0.5, color: 'black', bk_color: 'white' },
        objects: {
          _LeftWall: wall([[-1, -1], [-1, 601], [1, 601], [1, -1]]),
          _BottomWall: wall([[-1, -1], [-1, 1], [601, 1], [601, -1]]),
          _RightWall: wall([[599, -1], [599, 601], [601, 601], [601, -1]]),
          _TopWall: wall([[-1, 599], [-1, 601], [601, 601], [601, 599]]),
        },
        blocks: {},
        constraints: {},
        gcond: null,
      },
      tools: {},
      toolNames: [],
      sucText: 'Get the red ball into the green cup',
    };
  }

  // ----- geometry ------------------------------------------------------------------------------
  const num = (v) => Number(v);
  const pt = (p) => [num(p[0]), num(p[1])];
  // Twice the signed area, counter-clockwise positive (y up): a clockwise polygon is negative.
  function area2(poly) {
    let a = 0;
    for (let i = 0; i < poly.length; i++) {
      const [x1, y1] = pt(poly[i]);
      const [x2, y2] = pt(poly[(i + 1) % poly.length]);
      a += x1 * y2 - x2 * y1;
    }
    return a;
  }
  const cross = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);

  function segmentsCross(a, b, c, d) {
    const d1 = cross(c, d, a);
    const d2 = cross(c, d, b);
    const d3 = cross(a, b, c);
    const d4 = cross(a, b, d);
    return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
  }

  // Why an open chain of vertices cannot become a convex polygon, or null: every turn must go
  // the same way and, closed, the chain must wind once.
  function convexProblem(poly, closed) {
    const p = poly.map(pt);
    const n = p.length;
    let sign = 0;
    const turns = closed ? n : n - 2;
    for (let i = 0; i < turns; i++) {
      const c = cross(p[i], p[(i + 1) % n], p[(i + 2) % n]);
      if (Math.abs(c) < 1e-9) continue;
      if (sign && Math.sign(c) !== sign) return `the turn at vertex ${(i + 1) % n} goes the other way (concave)`;
      sign = Math.sign(c);
    }
    let total = 0;
    for (let i = 0; i < turns; i++) {
      const a = [p[(i + 1) % n][0] - p[i][0], p[(i + 1) % n][1] - p[i][1]];
      const b = [p[(i + 2) % n][0] - p[(i + 1) % n][0], p[(i + 2) % n][1] - p[(i + 1) % n][1]];
      total += Math.atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1]);
    }
    if (Math.abs(total) > 2 * Math.PI + 1e-6) return 'it winds more than once (self-intersecting)';
    return null;
  }

  // The polygon listed clockwise (y up), as the engine needs it.
  function clockwise(poly) {
    return area2(poly) > 0 ? poly.slice().reverse() : poly;
  }

  function selfIntersects(poly) {
    const n = poly.length;
    for (let i = 0; i < n; i++) {
      for (let j = i + 2; j < n; j++) {
        if (i === 0 && j === n - 1) continue;
        if (segmentsCross(pt(poly[i]), pt(poly[(i + 1) % n]), pt(poly[j]), pt(poly[(j + 1) % n]))) return true;
      }
    }
    return false;
  }

  // A simple polygon split into convex clockwise pieces: ear clipping, then neighbouring
  // triangles merged while the union stays convex (Hertel and Mehlhorn's greedy pass).
  function convexPieces(poly) {
    let rest = (area2(poly) < 0 ? poly.slice().reverse() : poly.slice()).map(pt); // counter-clockwise
    const tris = [];
    let guard = 0;
    while (rest.length > 3 && guard++ < 1000) {
      const n = rest.length;
      let cut = false;
      for (let i = 0; i < n; i++) {
        const a = rest[(i + n - 1) % n];
        const b = rest[i];
        const c = rest[(i + 1) % n];
        if (cross(a, b, c) <= 1e-9) continue;
        const inside = rest.some((q) => q !== a && q !== b && q !== c && cross(a, b, q) >= 0 && cross(b, c, q) >= 0 && cross(c, a, q) >= 0);
        if (inside) continue;
        tris.push([a, b, c]);
        rest.splice(i, 1);
        cut = true;
        break;
      }
      if (!cut) break;
    }
    if (rest.length === 3 && Math.abs(area2(rest)) > 1e-9) tris.push(rest);
    let pieces = tris;
    let merged = true;
    while (merged) {
      merged = false;
      outer: for (let i = 0; i < pieces.length; i++) {
        for (let j = i + 1; j < pieces.length; j++) {
          const u = union(pieces[i], pieces[j]);
          if (u && !convexProblem(u, true)) {
            pieces = pieces.filter((_, k) => k !== i && k !== j).concat([u]);
            merged = true;
            break outer;
          }
        }
      }
    }
    return pieces.map((p) => p.slice().reverse()); // clockwise
  }

  // Two counter-clockwise polygons that share an edge, as one polygon (null if they share none).
  function union(p, q) {
    const same = (a, b) => a[0] === b[0] && a[1] === b[1];
    for (let i = 0; i < p.length; i++) {
      const a = p[i];
      const b = p[(i + 1) % p.length];
      for (let j = 0; j < q.length; j++) {
        if (same(q[j], b) && same(q[(j + 1) % q.length], a)) {
          const out = [];
          for (let k = 0; k < p.length; k++) out.push(p[(i + 1 + k) % p.length]);
          for (let k = 2; k < q.length; k++) out.push(q[(j + k) % q.length]);
          return out;
        }
      }
    }
    return null;
  }

  // ----- objects -----------------------------------------------------------------------------
  // Every point of an object, as [owner array, index] pairs, so edits can move them in place.
  function pointRefs(o) {
    const refs = [];
    const all = (arr) => arr.forEach((_, i) => refs.push([arr, i]));
    if (o.vertices) all(o.vertices);
    if (o.position) refs.push([o, 'position']);
    if (o.p1) refs.push([o, 'p1'], [o, 'p2']);
    if (o.points) all(o.points);
    if (o.polys) o.polys.forEach(all);
    return refs;
  }

  const round = (v) => Math.round(v * 100) / 100;
  // Move every point of o by f, in place: a coordinate that does not change keeps the text it
  // was read with (serialize), so an edit rewrites only the numbers it changes.
  function mapPoints(o, f) {
    for (const [arr, i] of pointRefs(o)) {
      const q = f(pt(arr[i]));
      if (!Array.isArray(arr[i])) arr[i] = [0, 0];
      for (const k of [0, 1]) if (Number(arr[i][k]) !== round(q[k])) arr[i][k] = round(q[k]);
    }
  }

  // Give ``live`` the geometry of ``fresh`` (the same object, edited), changing only what differs.
  function assignGeometry(live, fresh) {
    const src = pointRefs(fresh);
    const dst = pointRefs(live);
    if (src.length !== dst.length) return false;
    dst.forEach(([arr, i], n) => {
      const q = pt(src[n][0][src[n][1]]);
      for (const k of [0, 1]) if (Number(arr[i][k]) !== q[k]) arr[i][k] = q[k];
    });
    if (fresh.radius !== undefined && Number(live.radius) !== Number(fresh.radius)) live.radius = fresh.radius;
    return true;
  }

  function bbox(o) {
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    const pad = o.type === 'Ball' ? num(o.radius) : o.width !== undefined ? num(o.width) / 2 : 0;
    for (const [arr, i] of pointRefs(o)) {
      const [x, y] = pt(arr[i]);
      x0 = Math.min(x0, x - pad), y0 = Math.min(y0, y - pad), x1 = Math.max(x1, x + pad), y1 = Math.max(y1, y + pad);
    }
    return [x0, y0, x1, y1];
  }

  function rotate(o, angle, centre) {
    const [cx, cy] = centre;
    const c = Math.cos(angle), s = Math.sin(angle);
    mapPoints(o, ([x, y]) => [cx + (x - cx) * c - (y - cy) * s, cy + (x - cx) * s + (y - cy) * c]);
  }

  // Scale about ``origin`` by (sx, sy) > 0 (a mirror would turn clockwise polygons around).
  function scale(o, sx, sy, origin) {
    const [ox, oy] = origin;
    mapPoints(o, ([x, y]) => [ox + (x - ox) * sx, oy + (y - oy) * sy]);
    if (o.type === 'Ball') o.radius = round(Math.max(1, num(o.radius) * Math.sqrt(sx * sy)));
  }

  function contains(poly, [x, y]) {
    let inside = false;
    for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
      const [xi, yi] = pt(poly[i]);
      const [xj, yj] = pt(poly[j]);
      if (yi > y !== yj > y && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) inside = !inside;
    }
    return inside;
  }

  function segmentDistance(p, a, b) {
    const [dx, dy] = [b[0] - a[0], b[1] - a[1]];
    const t = Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy || 1)));
    return Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
  }

  // Is world point p on object o (within ``slack`` px)?
  function hits(o, p, slack) {
    const s = slack || 0;
    if (o.type === 'Ball') return Math.hypot(p[0] - num(o.position[0]), p[1] - num(o.position[1])) <= num(o.radius) + s;
    if (o.type === 'Segment') return segmentDistance(p, pt(o.p1), pt(o.p2)) <= num(o.width) / 2 + s;
    if (o.type === 'Container') {
      const q = o.points.map(pt);
      for (let i = 0; i + 1 < q.length; i++) if (segmentDistance(p, q[i], q[i + 1]) <= num(o.width) + s) return true;
      return contains(q, p);
    }
    if (o.polys) return o.polys.some((poly) => contains(poly, p));
    return o.vertices ? contains(o.vertices, p) : false;
  }

  function uniqueName(taken, base) {
    if (!taken.has(base)) return base;
    for (let i = 2; ; i++) if (!taken.has(`${base}${i}`)) return `${base}${i}`;
  }

  function rect(x0, y0, x1, y1) {
    const [a, b] = [Math.min(x0, x1), Math.max(x0, x1)];
    const [c, d] = [Math.min(y0, y1), Math.max(y0, y1)];
    return [[a, c], [a, d], [b, d], [b, c]]; // clockwise, y up
  }

  return {
    WORLD, TOOL_BOX, textFormat, parse, serialize, newLevel, area2, convexProblem, clockwise, selfIntersects, convexPieces,
    pointRefs, mapPoints, assignGeometry, bbox, rotate, scale, hits, uniqueName, rect, round, pt,
  };
})();

if (typeof module !== 'undefined') module.exports = VTModel;
