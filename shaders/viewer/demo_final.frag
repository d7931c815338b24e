// DemoChain's second pass (a STAND-IN for the real chain): PixelSize blocks sampled at their
// centre, outlines where a block's 4-neighbour is background, ordered dither with an 8x8 Bayer
// matrix in DitherSize cells and `levels` levels per channel.
uniform sampler2D lit;
uniform sampler2D depth;
uniform int pixel_size;
uniform int dither_size;
uniform int levels;
uniform bool dither_on;
uniform bool outline;
uniform vec3 outline_color;

out vec4 frag_color;

float bayer8(ivec2 q) {
    int x = q.x & 7, y = q.y & 7, a = x ^ y;
    int v = ((a & 1) << 5) | ((y & 1) << 4) | ((a & 2) << 2) | ((y & 2) << 1) | ((a & 4) >> 1)
          | ((y & 4) >> 2);
    return (float(v) + 0.5) / 64.0 - 0.5;
}

ivec2 centre(ivec2 block) {
    return clamp(block * pixel_size + pixel_size / 2, ivec2(0), textureSize(lit, 0) - 1);
}

bool background_at(ivec2 block) {
    return texelFetch(depth, centre(block), 0).r >= 1.0;
}

void main() {
    ivec2 block = ivec2(gl_FragCoord.xy) / pixel_size;
    vec3 c = texelFetch(lit, centre(block), 0).rgb;
    float L = float(levels - 1);
    float thr = dither_on ? bayer8(block / dither_size) : 0.0;
    c = clamp(floor(c * L + 0.5 + thr) / L, 0.0, 1.0);
    if (outline && !background_at(block)
        && (background_at(block + ivec2(1, 0)) || background_at(block - ivec2(1, 0))
            || background_at(block + ivec2(0, 1)) || background_at(block - ivec2(0, 1)))) {
        c = outline_color;
    }
    frag_color = vec4(c, 1.0);
}
