// Patches applied to chipmunk-js 6.1.1's source when the core is bundled. The speed patches
// replace a data structure by a faster one with the *same* observable behaviour: the same
// equalities between keys, the same iteration orders, the same arithmetic in the same order.
// One determinism patch makes every browser use the min/max that node uses.
// So a patched engine steps every scene to the same bits as the stock one; tests check this
// on every distinct human placement against the stock build (dist/vtcore-stock.js) and the
// original engine's recorded final states. A patch whose text is not found fails the build,
// so a different chipmunk version can never be patched by accident.

export const PATCHES = [
  {
    // chipmunk-js picks Math.min/Math.max in Firefox and its own ternaries elsewhere. They
    // differ on signed zeros (Math.max(-0, 0) is 0, the ternary's is -0) and NaN, so Firefox
    // could step a scene differently from node, which produced the reference outcomes. Every
    // runtime now uses the ternaries, as node always did.
    why: 'the same min/max in every browser',
    find: "if (typeof window === 'object' && window.navigator.userAgent.indexOf('Firefox') > -1){",
    replace: 'if (false) { // virtualtools: the ternaries everywhere, as in node',
    count: 1,
  },
  {
    why:
      'hashPair built a string ("3 12") for every arbiter lookup, contact and handler lookup. ' +
      'Its arguments are small non-negative integers (shape ids, vertex indices, collision ' +
      'types), so lo * 2^21 + hi is equal exactly when the strings are equal -- including the ' +
      'deliberate symmetry and the contact-hash coincidences chipmunk accepts. (Exact while ' +
      'ids stay below 2^21: space.js resets the shape-id counter for every space it builds.)',
    find: "return a < b ? a + ' ' + b : b + ' ' + a;",
    replace: 'return a < b ? a * 2097152 + b : b * 2097152 + a;',
    count: 1,
  },
  // The arbiter cache: an object keyed by the pair hash, iterated with for-in every step.
  // Numeric keys would reorder a plain object's iteration (integer keys come first,
  // ascending), so the cache becomes a Map, which keeps the string-keyed object's insertion
  // order, including re-insertion after delete.
  { why: 'arbiter cache as a Map', find: 'this.cachedArbiters = {};', replace: 'this.cachedArbiters = new Map();', count: 1 },
  {
    why: 'arbiter cache as a Map (removing a shape)',
    find: 'for (var hash in this.cachedArbiters)\n\t{\n\t\tvar arb = this.cachedArbiters[hash];',
    replace: 'for (var [hash, arb] of this.cachedArbiters)\n\t{',
    count: 1,
  },
  {
    why: 'arbiter cache as a Map (removing a shape)',
    find: '\t\t\tdelete this.cachedArbiters[hash];\n\t\t}\n\t}\n};',
    replace: '\t\t\tthis.cachedArbiters.delete(hash);\n\t\t}\n\t}\n};',
    count: 1,
  },
  {
    why: 'arbiter cache as a Map (uncache)',
    find: 'delete this.cachedArbiters[hashPair(arb.a.hashid, arb.b.hashid)];',
    replace: 'this.cachedArbiters.delete(hashPair(arb.a.hashid, arb.b.hashid));',
    count: 1,
  },
  {
    why: 'arbiter cache as a Map (waking a component)',
    find: 'this.cachedArbiters[hashPair(a.hashid, b.hashid)] = arb;',
    replace: 'this.cachedArbiters.set(hashPair(a.hashid, b.hashid), arb);',
    count: 1,
  },
  {
    why: 'arbiter cache as a Map (collision)',
    find:
      'var arb = space.cachedArbiters[arbHash];\n\t\tif (!arb){\n\t\t\t' +
      'arb = space.cachedArbiters[arbHash] = new Arbiter(a, b);',
    replace:
      'var arb = space.cachedArbiters.get(arbHash);\n\t\tif (!arb){\n\t\t\t' +
      'arb = new Arbiter(a, b); space.cachedArbiters.set(arbHash, arb);',
    count: 1,
  },
  {
    why: 'arbiter cache as a Map (the per-step filter)',
    find:
      'for(hash in this.cachedArbiters) {\n\t\t\tif(!this.arbiterSetFilter(this.cachedArbiters[hash])) {\n' +
      '\t\t\t\tdelete this.cachedArbiters[hash];',
    replace:
      'this.cachedArbiters.forEach((arb_, hash) => {\n\t\t\tif(!this.arbiterSetFilter(arb_)) {\n' +
      '\t\t\t\tthis.cachedArbiters.delete(hash);',
    count: 1,
  },
  {
    why: 'arbiter cache as a Map (the per-step filter: close the callback)',
    find: '\t\t\t\tthis.cachedArbiters.delete(hash);\n\t\t\t}\n\t\t}\n',
    replace: '\t\t\t\tthis.cachedArbiters.delete(hash);\n\t\t\t}\n\t\t});\n',
    count: 1,
  },
  // Debug counters incremented in the solver and the collision code and never read. Past
  // 2^30 (a few thousand simulations in one worker) an increment allocates a heap number, so
  // they slowed a long-lived worker down; dropping them changes no state the engine reads.
  { why: 'unread counter numApplyImpulse', find: 'numApplyImpulse++;', replace: '', count: 1 },
  { why: 'unread counter numApplyContact', find: 'numApplyContact++;', replace: '', count: 1 },
  { why: 'unread counter numContacts', find: 'numContacts++;', replace: '', count: 1 },
  { why: 'unread counter numNodes', find: 'numNodes++;', replace: '', count: 1 },
  { why: 'unread counter numLeaves', find: 'numLeaves++;', replace: '', count: 1 },
  { why: 'unread counter numPairs', find: 'numPairs++;', replace: '', count: 1 },
  // The dynamic tree's leaves: an object keyed by shape id, walked with for-in twice a step.
  // for-in over integer keys visits them in ascending order, so a list kept sorted by id
  // gives the same order; the object stays for lookups by id.
  { why: 'leaf list', find: '\tthis.leaves = {};', replace: '\tthis.leaves = {};\n\tthis.leafList = [];', count: 1 },
  {
    why: 'leaf list (insert, keeping ascending ids)',
    find: '\tthis.leaves[hashid] = leaf;\n',
    replace:
      '\tthis.leaves[hashid] = leaf;\n\tleaf.leafId = hashid;\n' +
      '\tfor (var k = this.leafList.push(leaf) - 1; k > 0 && this.leafList[k - 1].leafId > hashid; k--) {\n' +
      '\t\tthis.leafList[k] = this.leafList[k - 1];\n\t\tthis.leafList[k - 1] = leaf;\n\t}\n',
    count: 1,
  },
  {
    why: 'leaf list (remove)',
    find: '\tdelete this.leaves[hashid];\n',
    replace: '\tdelete this.leaves[hashid];\n\tthis.leafList.splice(this.leafList.indexOf(leaf), 1);\n',
    count: 1,
  },
  {
    why: 'leaf list (reindex: leaf updates never add or remove leaves)',
    find: '\tvar hashid,\n\t\tleaves = this.leaves;\n\tfor (hashid in leaves)\n\t{\n\t\tleaves[hashid].update(this);\n\t}',
    replace: '\tvar leafList = this.leafList;\n\tfor (var li = 0; li < leafList.length; li++)\n\t{\n\t\tleafList[li].update(this);\n\t}',
    count: 1,
  },
  {
    // for-in skips a key deleted before it is reached; walking a copy and skipping leaves no
    // longer in the tree keeps that if a callback removes shapes.
    why: 'leaf list (each)',
    find: '\tvar hashid;\n\tfor(hashid in this.leaves)\n\t{\n\t\tfunc(this.leaves[hashid].obj);\n\t}',
    replace:
      '\tvar list = this.leafList.slice();\n\tfor(var li = 0; li < list.length; li++)\n\t{\n' +
      '\t\tif (this.leaves[list[li].leafId] === list[li]) func(list[li].obj);\n\t}',
    count: 1,
  },
];

// Applies the patches to the engine's source text; throws if any is not found as expected.
export function patchEngine(source) {
  let out = source;
  for (const p of PATCHES) {
    const n = out.split(p.find).length - 1;
    if (n !== p.count) throw new Error(`engine patch "${p.why}": expected ${p.count} match(es), found ${n}`);
    out = out.split(p.find).join(p.replace);
  }
  return out;
}
