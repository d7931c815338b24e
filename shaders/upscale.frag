// Stage 10: the final W x H image, each pixel its block's colour (nearest neighbour).
uniform sampler2D u_blocks;
uniform int u_P;
out vec4 o_color;
void main() {
    o_color = texelFetch(u_blocks, ivec2(gl_FragCoord.xy) / u_P, 0);
}
