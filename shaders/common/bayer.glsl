// eq. (10): the paper's 8x8 dither matrix (Bayer's plus one, entries 1..64), row-major:
//      1 49 13 61  4 52 16 64
//     33 17 45 29 36 20 48 32
//      9 57  5 53 12 60  8 56
//     41 25 37 21 44 28 40 24
//      3 51 15 63  2 50 14 62
//     35 19 47 31 34 18 46 30
//     11 59  7 55 10 58  6 54
//     43 27 39 23 42 26 38 22
// Computed by bit interleaving instead of looked up: llvmpipe turns a dynamically indexed
// constant array into a chain of selects over all 64 entries. Entry (row r, column c) - 1 has
// the bits of r ^ c at positions 5, 3, 1 and those of c at 4, 2, 0 (lowest bit first).
int bayer_paper(int r, int c) {
    int e = r ^ c;
    return 1 + (((e & 1) << 5) | ((c & 1) << 4) | ((e & 2) << 2) | ((c & 2) << 1)
                | ((e & 4) >> 1) | ((c & 4) >> 2));
}

#ifdef DITHER_SIZE
// eq. (11): R = (Y mod 8) * 8 + (X mod 8) on the dither cell grid (cell = block / DitherSize);
// DITHER_SIZE compile-time (a division by a uniform is scalarised by llvmpipe).
int bayer_entry(ivec2 block) {
    ivec2 cell = (block / DITHER_SIZE) & 7;
    return bayer_paper(cell.y, cell.x);
}
#endif
