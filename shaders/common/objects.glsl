// Per-object settings (docs/objects.md) through the ID buffer: the G-buffer's object id of a
// pixel or of a block's centre sample, and the object table (ObjectTable, passes/objects.py):
//   texel (id, 0) = (toon bands: -1 the chain's / 0 off / n, outline, edges, dither) (1 = on)
//   texel (id, 1) = (outline colour sRGB, 1 if the object has its own colour)
//   texel (id, 2).x = the object's palette: 0 = the chain's, k = ObjectTable.palettes[k - 1]
//   texel (id, 2).yz = the line stage's outer / inner lines of the object (1 = on; issue 20)
// Row id 0 is the background: every setting as the chain.
uniform sampler2D u_ids;        // R32F object ids: the full-resolution or the block G-buffer
uniform sampler2D u_objects;    // (objects + 1) x 2 RGBA32F
uniform int u_ids_P;            // PixelSize for a full-resolution id buffer, 1 for a block one

int object_at(ivec2 q) {
    ivec2 size = textureSize(u_ids, 0);
    int id = int(texelFetch(u_ids, clamp(q, ivec2(0), size - 1), 0).r + 0.5);
    return id > 0 && id < textureSize(u_objects, 0).x ? id : 0;
}

// the object of block b: the id at its centre pixel (common/blocks.glsl's block_center)
int block_object(ivec2 b) {
    if (u_ids_P <= 1) return object_at(b);
    ivec2 size = textureSize(u_ids, 0);
    return object_at(min(b * u_ids_P + u_ids_P / 2, size - 1));
}

vec4 object_flags(int id) { return texelFetch(u_objects, ivec2(id, 0), 0); }
vec4 object_color(int id) { return texelFetch(u_objects, ivec2(id, 1), 0); }
int object_palette(int id) { return int(texelFetch(u_objects, ivec2(id, 2), 0).x + 0.5); }
