// eq. (10): the paper's 8x8 dither matrix (Bayer's plus one, entries 1..64), row-major.
const int BAYER_PAPER[64] = int[64](
     1, 49, 13, 61,  4, 52, 16, 64,
    33, 17, 45, 29, 36, 20, 48, 32,
     9, 57,  5, 53, 12, 60,  8, 56,
    41, 25, 37, 21, 44, 28, 40, 24,
     3, 51, 15, 63,  2, 50, 14, 62,
    35, 19, 47, 31, 34, 18, 46, 30,
    11, 59,  7, 55, 10, 58,  6, 54,
    43, 27, 39, 23, 42, 26, 38, 22);

// eq. (11): R = (Y mod 8) * 8 + (X mod 8) on the dither cell grid (cell = block / DitherSize).
int bayer_entry(ivec2 block, int dither_size) {
    ivec2 cell = block / dither_size;
    return BAYER_PAPER[(cell.y % 8) * 8 + (cell.x % 8)];
}
