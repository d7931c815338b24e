// Draws a chain texture into the viewport (pixelview/viewer/blit.py). Chain textures store the
// image top in row 0, so FLIP_Y reads row 0 at the top of the viewport. The sampler is set to
// nearest by the caller. Values are mapped from value_range to 0..1 (for float stages), one- and
// two-channel textures are shown as grey and red-green. The final image is drawn from its block
// image (one texel per block, nearest): the blocks the viewport covers, no full-size upscale.
uniform sampler2D tex;
uniform int channels;
uniform int channel;        // >= 0: show only this channel, as grey
uniform vec2 value_range;
uniform bool flip_y;
uniform vec2 shift;         // the image moved by this much (texture units, x right, y down)
uniform vec2 crop;          // the part of the texture the viewport shows, from its top-left
in vec2 uv;
out vec4 frag_color;

void main() {
    // clamped to the edge texels
    vec2 t = vec2(uv.x, flip_y ? 1.0 - uv.y : uv.y) * crop - shift;
    vec4 v = texture(tex, t);
    if (channel >= 0) v = vec4(v[channel]);
    vec3 c = (v.rgb - value_range.x) / max(value_range.y - value_range.x, 1e-20);
    if (channels == 1) {
        c = c.rrr;
    } else if (channels == 2) {
        c = vec3(c.rg, 0.0);
    }
    frag_color = vec4(clamp(c, 0.0, 1.0), 1.0);
}
