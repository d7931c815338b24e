// The line stage's state on the block grid (issue 20; docs/lines.md; reference/lines.py):
// RGBA32F per block: r = line block (1/0), g = outer class (1/0), b = the N4 side whose colour a
// block the thinning removed takes (-1 = none / its own), a = region key (-1 background, else
// the object id; 0 on an input without ids).
// N4, the order of every rule: right, left, up (previous row), down.
const ivec2 N4[4] = ivec2[4](ivec2(1, 0), ivec2(-1, 0), ivec2(0, -1), ivec2(0, 1));
