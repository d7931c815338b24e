// The block grid of stage 8: block b covers pixels [b P, min((b+1) P, size)) on each axis.
uniform int u_P;
uniform ivec2 u_full_size;
ivec2 block_origin(ivec2 b) { return b * u_P; }
ivec2 block_end(ivec2 b) { return min((b + 1) * u_P, u_full_size); }   // exclusive
ivec2 block_center(ivec2 b) { return min(b * u_P + u_P / 2, u_full_size - 1); }
