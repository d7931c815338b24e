// A triangle that covers the target; no vertex buffer (gl_VertexID only). With DEPTH_FAR it lies
// on the far plane (window depth 1): drawn with depth test '>' against a G-buffer's depth (cleared
// to 1), only pixels that geometry covers run the fragment shader; llvmpipe rejects the others in
// whole blocks before shading, so background pixels cost nothing.
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
#ifdef DEPTH_FAR
    gl_Position = vec4(p * 2.0 - 1.0, 1.0, 1.0);
#else
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
#endif
}
