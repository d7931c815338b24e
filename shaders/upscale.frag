// Stage 10: the final W x H image, each pixel its block's colour (nearest neighbour).
// PIXEL_P = PixelSize, compile-time: a division by a constant is a multiply and a shift, where
// llvmpipe scalarises an integer division by a uniform (12 ms vs 3 ms at 1280x720).
uniform sampler2D u_blocks;
out vec4 o_color;
void main() {
    o_color = texelFetch(u_blocks, ivec2(gl_FragCoord.xy) / PIXEL_P, 0);
}
