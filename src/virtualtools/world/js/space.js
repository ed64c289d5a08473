// Building a chipmunk-js space from a prepared level, exactly as the original does:
// construction order (ORIGINAL-SEMANTICS §3.6) and mass arithmetic with the engine's own
// helpers (§3.7), so that trajectories are bit-identical to the game people played.
'use strict';

const cp = require('chipmunk');
const { containerWalls, containerSensor } = require('./level');

const SOLID = 100;
const SENSOR = 101;
const BLOCKED = 103;

function setMaterial(shape, p) {
  shape.setElasticity(p.elasticity);
  shape.setFriction(p.friction);
  shape.setCollisionType(SOLID);
}

function recentre(flat, c) {
  const out = new Array(flat.length);
  for (let i = 0; i < flat.length; i += 2) {
    out[i] = flat[i] - c.x;
    out[i + 1] = flat[i + 1] - c.y;
  }
  return out;
}

// Shapes are mapped to their objects outside the shape, so chipmunk's hot paths keep seeing
// one shape layout (an added property would change the objects' hidden class in V8).
const owners = new WeakMap();
function tag(shape, rec) {
  owners.set(shape, rec);
  return shape;
}
function ownerOf(shape) {
  return owners.get(shape);
}

function addStaticObject(space, p, rec) {
  const sb = space.staticBody;
  const zero = cp.v(0, 0);
  const solid = (shape) => {
    setMaterial(shape, p);
    rec.shapes.push(space.addShape(tag(shape, rec)));
  };
  switch (p.type) {
    case 'Poly':
      solid(new cp.PolyShape(sb, p.verts, zero));
      break;
    case 'Ball':
      solid(new cp.CircleShape(sb, p.radius, cp.v(p.position[0], p.position[1])));
      break;
    case 'Segment':
      solid(new cp.SegmentShape(sb, cp.v(p.p1[0], p.p1[1]), cp.v(p.p2[0], p.p2[1]), p.radius));
      break;
    case 'Compound':
      for (const piece of p.polys) solid(new cp.PolyShape(sb, piece, zero));
      break;
    case 'Container':
      for (const wall of p.walls) solid(new cp.PolyShape(sb, wall, zero));
      rec.sensor = addSensor(space, new cp.PolyShape(sb, p.sensor, zero), rec, SENSOR);
      rec.opening = [cp.v(p.points[0][0], p.points[0][1]), cp.v(...p.points[p.points.length - 1])];
      break;
    case 'Goal':
      rec.sensor = addSensor(space, new cp.PolyShape(sb, p.verts, zero), rec, SENSOR);
      break;
    default:
      throw new Error(`object ${p.name}: unknown type ${p.type}`);
  }
}

function addSensor(space, shape, rec, type) {
  shape.setSensor(true);
  shape.setElasticity(0);
  shape.setFriction(0);
  shape.setCollisionType(type);
  rec.sensorShapes.push(space.addShape(tag(shape, rec)));
  return shape;
}

function addDynamicPoly(space, p, rec) {
  const c = cp.centroidForPoly(p.verts);
  const local = recentre(p.verts, c);
  const mass = p.density * cp.areaForPoly(local);
  const body = new cp.Body(mass, cp.momentForPoly(mass, local, cp.v(0, 0)));
  body.setPos(c);
  space.addBody(body);
  const shape = new cp.PolyShape(body, local, cp.v(0, 0));
  setMaterial(shape, p);
  rec.shapes.push(space.addShape(tag(shape, rec)));
  return body;
}

function addDynamicBall(space, p, rec) {
  const r = p.radius;
  const mass = p.density * (Math.PI * r * r);
  const body = new cp.Body(mass, cp.momentForCircle(mass, 0, r, cp.v(0, 0)));
  body.setPos(cp.v(p.position[0], p.position[1]));
  space.addBody(body);
  const shape = new cp.CircleShape(body, r, cp.v(0, 0));
  setMaterial(shape, p);
  rec.shapes.push(space.addShape(tag(shape, rec)));
  return body;
}

function addDynamicSegment(space, p, rec) {
  const a = cp.v(p.p1[0], p.p1[1]);
  const b = cp.v(p.p2[0], p.p2[1]);
  const mid = cp.v((a.x + b.x) / 2, (a.y + b.y) / 2);
  const la = cp.v(a.x - mid.x, a.y - mid.y);
  const lb = cp.v(b.x - mid.x, b.y - mid.y);
  const mass = p.density * cp.areaForSegment(a, b, p.radius);
  const body = new cp.Body(mass, cp.momentForSegment(mass, la, lb));
  body.setPos(mid);
  space.addBody(body);
  const shape = new cp.SegmentShape(body, la, lb, p.radius);
  setMaterial(shape, p);
  rec.shapes.push(space.addShape(tag(shape, rec)));
  return body;
}

// A compound's shapes go into the space while its body still sits at the origin; the body is
// added and moved to the centroid afterwards (§3.6). The moment is summed about C directly
// with each piece's offset (§3.7).
function addDynamicCompound(space, p, rec, polys) {
  const pieces = [];
  let sx = 0;
  let sy = 0;
  let area = 0;
  for (const verts of polys) {
    const c = cp.centroidForPoly(verts);
    const local = recentre(verts, c);
    const a = cp.areaForPoly(local);
    sx += c.x * a;
    sy += c.y * a;
    area += a;
    pieces.push({ c, local, a });
  }
  const C = cp.v(sx / area, sy / area);
  let moment = 0;
  for (const q of pieces) {
    q.offset = cp.v(q.c.x - C.x, q.c.y - C.y);
    moment += cp.momentForPoly(p.density * q.a, q.local, q.offset);
  }
  const body = new cp.Body(p.density * area, moment);
  for (const q of pieces) {
    const shape = new cp.PolyShape(body, q.local, q.offset);
    setMaterial(shape, p);
    rec.shapes.push(space.addShape(tag(shape, rec)));
  }
  space.addBody(body);
  body.setPos(C);
  return body;
}

// A dynamic container's body is added first, then its walls and sensor, built from the
// points recentred on the point polygon's centroid; the body is moved last (§3.3, §3.6, §3.7).
function addDynamicContainer(space, p, rec) {
  const c = cp.centroidForPoly([].concat(...p.points));
  const local = p.points.map((q) => [q[0] - c.x, q[1] - c.y]);
  const geo = { walls: containerWalls(local, p.radius), sensor: containerSensor(local) };
  const r = p.radius;
  let area = Math.PI * r * r;
  let moment = 0;
  for (let i = 0; i < local.length - 1; i++) {
    const a = cp.v(local[i][0], local[i][1]);
    const b = cp.v(local[i + 1][0], local[i + 1][1]);
    const dx = a.x - b.x;
    const dy = a.y - b.y;
    const len = Math.sqrt(dx * dx + dy * dy);
    area += 2 * r * len;
    moment += cp.momentForSegment(p.density * 2 * r * len, a, b);
  }
  const body = new cp.Body(p.density * area, moment);
  space.addBody(body);
  for (const wall of geo.walls) {
    const shape = new cp.PolyShape(body, wall, cp.v(0, 0));
    setMaterial(shape, p);
    rec.shapes.push(space.addShape(tag(shape, rec)));
  }
  rec.sensor = addSensor(space, new cp.PolyShape(body, geo.sensor, cp.v(0, 0)), rec, SENSOR);
  rec.opening = [cp.v(...local[0]), cp.v(...local[local.length - 1])];
  rec.openingLocal = true;
  body.setPos(c);
  return body;
}

function addObject(space, p, polysOverride) {
  const rec = { name: p.name, type: p.type, dynamic: p.dynamic, body: null, shapes: [], sensorShapes: [], sensor: null };
  if (!p.dynamic) {
    addStaticObject(space, p, rec);
    return rec;
  }
  switch (p.type) {
    case 'Poly':
      rec.body = addDynamicPoly(space, p, rec);
      break;
    case 'Ball':
      rec.body = addDynamicBall(space, p, rec);
      break;
    case 'Segment':
      rec.body = addDynamicSegment(space, p, rec);
      break;
    case 'Compound':
      rec.body = addDynamicCompound(space, p, rec, polysOverride || p.polys);
      break;
    case 'Container':
      rec.body = addDynamicContainer(space, p, rec);
      break;
    default:
      throw new Error(`object ${p.name}: type ${p.type} cannot be dynamic`);
  }
  if (p.velocity) rec.body.setVel(cp.v(p.velocity[0], p.velocity[1]));
  return rec;
}

function addBlock(space, b) {
  const rec = { name: b.name, type: 'Block', dynamic: false, body: null, shapes: [], sensorShapes: [], sensor: null };
  rec.sensor = addSensor(space, new cp.PolyShape(space.staticBody, b.verts, cp.v(0, 0)), rec, BLOCKED);
  return rec;
}

// Build the whole space: objects in file order, then blocks, then the placed tool (a density-1
// Compound named PLACED with the world's default materials, §4.2).
function buildSpace(level, toolPolys, gravity) {
  cp.resetShapeIdCounter();
  const space = new cp.Space();
  space.gravity = cp.v(0, -(gravity === undefined ? level.gravity : gravity));
  space.iterations = 10;
  const records = [];
  const byName = Object.create(null);
  for (const p of level.objects) {
    const rec = addObject(space, p);
    records.push(rec);
    byName[p.name] = rec;
  }
  for (const b of level.blocks) addBlock(space, b);
  if (toolPolys) {
    const p = {
      name: 'PLACED',
      type: 'Compound',
      density: 1,
      dynamic: true,
      friction: level.defaults.friction,
      elasticity: level.defaults.elasticity,
      velocity: null,
    };
    const rec = addObject(space, p, toolPolys);
    records.push(rec);
    byName.PLACED = rec;
  }
  return { space, records, byName, dynamic: records.filter((r) => r.dynamic) };
}

module.exports = { buildSpace, ownerOf, SOLID, SENSOR, BLOCKED };
