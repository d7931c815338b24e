// The pixel this fragment writes, in chain coordinates: row 0 = image top (every chain texture
// stores row 0 first), and neighbourhood reads with the replicate border.
ivec2 frag_pixel() { return ivec2(gl_FragCoord.xy); }
ivec2 clamp_pixel(ivec2 p, ivec2 size) { return clamp(p, ivec2(0), size - 1); }
