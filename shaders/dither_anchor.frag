// Stage 9a (docs/algorithm.md, "Dither anchors"): the matrix entry Mr[R] each block dithers with,
// on the block grid. ANCHOR_BLOCK: R from the block's coordinates on the camera's world block
// lattice (image block + u_offset). ANCHOR_SURFACE: R from world-space surface coordinates of the
// block's centre sample (triplanar by the dominant world normal axis), in square cells whose world
// size is the scene radius times a power of two: the smallest one covering DitherSize blocks at
// the sample's depth (so a cell spans 1..2 x DitherSize blocks on screen, and a zoom or a depth
// change switches the level only at powers of two). ANCHOR_MODEL (anchor 'surface' on a posed
// scene): the same cells on the model anchor the G-buffer wrote (gbuffer.frag, ANCHOR_OUT: the
// rest-pose position and its dominant normal axis) instead of the posed world position; a block
// without a finite anchor keeps the screen anchor's entry.
#include "common/bayer.glsl"
uniform int u_dither_size;
out vec4 o_index;

// mod 8 of any int by its low bits (two's complement: (-1) & 7 = 7); GLSL's % is undefined for
// negative operands
int entry(ivec2 cell) { return bayer_paper(cell.y & 7, cell.x & 7); }

#ifdef ANCHOR_BLOCK
uniform ivec2 u_offset;         // world lattice block of image block (0, 0), x right, y down,
                                // reduced modulo 8 DitherSize on the CPU (so >= 0)
void main() {
    ivec2 wb = ivec2(gl_FragCoord.xy) + u_offset;   // >= 0: integer division floors
    o_index = vec4(float(entry(wb / u_dither_size)));
}
#else
uniform sampler2D u_normal_depth;   // G-buffer: view-space normal, linear depth
uniform int u_P;                    // pixels per G-buffer texel step to the block centre
uniform bool u_block_gbuffer;       // the G-buffer is at block resolution (one texel a block)
uniform ivec2 u_full_size;
uniform vec2 u_half_extent;         // as the lighting: tan(fov/2) * (aspect, 1), or ortho halves
uniform bool u_ortho;
uniform vec2 u_pixel_offset;        // a snapped camera's lens shift (Camera.pixel_offset)
uniform mat3 u_view_to_world;       // rotation
uniform vec3 u_eye_rel;             // eye - scene centre, world
uniform float u_cell_rel;           // DitherSize blocks at the target depth / scene radius
uniform float u_radius;             // scene radius
uniform float u_z_ref;              // view depth of the orbit target
uniform float u_fixed_cell;         // > 0: every cell this world size (pixelate.grid 'surface':
                                    // DitherSize texels, pixelview/chain/texels.py)
#ifdef ANCHOR_MODEL
uniform sampler2D u_anchor;         // G-buffer: rest-pose position, 1 + dominant axis (0: none)
#endif
void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    // the block's centre pixel (a block-resolution G-buffer samples it unclamped, raster_proj)
    ivec2 c = u_block_gbuffer ? b * u_P + u_P / 2 : min(b * u_P + u_P / 2, u_full_size - 1);
    vec4 nd = texelFetch(u_normal_depth, u_block_gbuffer ? b : c, 0);
    float z = nd.w;
    if (z <= 0.0) { o_index = vec4(1.0); return; }             // background: never dithered
    vec2 pc = vec2(c) + u_pixel_offset;
    vec2 ndc = vec2((pc.x + 0.5) / float(u_full_size.x) * 2.0 - 1.0,
                    1.0 - (pc.y + 0.5) / float(u_full_size.y) * 2.0);
    vec3 pv = u_ortho ? vec3(ndc * u_half_extent, -z) : vec3(ndc * u_half_extent * z, -z);
#ifdef ANCHOR_MODEL
    vec4 a = texelFetch(u_anchor, u_block_gbuffer ? b : c, 0);
    vec3 p = a.xyz;
    int axis = int(a.w + 0.5) - 1;
    bool finite = !any(isnan(p)) && !any(isinf(p));
    if (axis < 0 || !finite) {                  // no anchor: the screen anchor's entry
        o_index = vec4(float(entry(b / u_dither_size)));
        return;
    }
    vec2 uv = axis == 0 ? p.yz : (axis == 1 ? p.xz : p.xy);
#else
    vec3 p = u_view_to_world * pv + u_eye_rel;
    vec3 n = abs(u_view_to_world * nd.xyz);
    vec2 uv = (n.x >= n.y && n.x >= n.z) ? p.yz : (n.y >= n.z ? p.xz : p.xy);
#endif
    float rel = u_ortho ? u_cell_rel : u_cell_rel * (z / u_z_ref);
    float cell = u_fixed_cell > 0.0 ? u_fixed_cell : u_radius * exp2(ceil(log2(rel)));
    ivec2 ij = ivec2(floor(uv / cell));
    o_index = vec4(float(entry(ij)));
}
#endif
