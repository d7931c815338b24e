// Per-object palettes (docs/objects.md): the blocks whose object uses palette u_index take the
// block of u_other (the dither with that palette), the others keep u_base's.
#include "common/objects.glsl"
uniform sampler2D u_base;
uniform sampler2D u_other;
uniform int u_index;
out vec4 o_color;
void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    bool mine = object_palette(block_object(b)) == u_index;
    o_color = mine ? texelFetch(u_other, b, 0) : texelFetch(u_base, b, 0);
}
