// Injected by the bundler: every Math.sin / Math.cos in the bundle (chipmunk-js included) is the
// deterministic fdlibm implementation of trig.js, so node and every browser agree to the bit.
import trig from './trig.js';

const sin = trig.sin;
const cos = trig.cos;
export { sin as 'Math.sin', cos as 'Math.cos' };
