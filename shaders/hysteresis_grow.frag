// Stage 6 (growth variant): one 3x3 growth step of the edge set through candidate pixels.
// Edges only grow, so the ping-pong target may keep stale zeros: every pixel of the new set is
// written and every other pixel is discarded, and an occlusion query then counts the new set.
// Drawn with the candidate mask (only candidates run). The 3x3 window comes from four gathers
// (common/window.glsl), with no loop exit: llvmpipe runs every iteration of a loop anyway.
#define WIN_R 1
#include "common/window.glsl"
uniform sampler2D u_class;
uniform sampler2D u_prev;
out vec4 o_edge;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    load_window(u_prev, p);
    float any_on = max(max(max(WIN(-1, -1), WIN(0, -1)), max(WIN(1, -1), WIN(-1, 0))),
                       max(max(WIN(0, 0), WIN(1, 0)), max(max(WIN(-1, 1), WIN(0, 1)), WIN(1, 1))));
    bool cand = texelFetch(u_class, p, 0).r > 0.25;
    // the window clamps to the border (replicate): a clamped texel repeats a real neighbour
    if (!(WIN(0, 0) > 0.5 || (cand && any_on > 0.5))) discard;
    o_edge = vec4(1.0);
}
