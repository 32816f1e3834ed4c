/* lincov C runtime, results_io.c: the results-file writer (lincov/results/binary.py format); needs <stdio.h>, <stdint.h>, <string.h>, <stdlib.h>.
 * Pasted into every mission.c that uses it by lincov/codegen/c.py (the program stays one file). */
/* ---- results file (little-endian, see lincov/results/binary.py) ---- */
static FILE *results_file;
static void put_bytes(const void *p, size_t n)
{
    if (fwrite(p, 1, n, results_file) != n) {
        fprintf(stderr, "error: cannot write the results file\n");
        exit(2);
    }
}
/* little-endian encodings into a record being built (one put_bytes a record: fewer calls) */
static void le_u64(unsigned char *b, uint64_t v)
{
    int i;
    for (i = 0; i < 8; ++i) b[i] = (unsigned char)(v >> (8 * i));
}
static void le_u32(unsigned char *b, uint32_t v)
{
    int i;
    for (i = 0; i < 4; ++i) b[i] = (unsigned char)(v >> (8 * i));
}
static void le_f64(unsigned char *b, double x)
{
    uint64_t v;
    memcpy(&v, &x, 8);
    le_u64(b, v);
}
static void put_u64(uint64_t v)
{
    unsigned char b[8];
    le_u64(b, v);
    put_bytes(b, 8);
}
static void put_u32(uint32_t v)
{
    unsigned char b[4];
    le_u32(b, v);
    put_bytes(b, 4);
}
static void put_u8(unsigned v) { unsigned char c = (unsigned char)v; put_bytes(&c, 1); }
static void put_f64(double x)
{
    unsigned char b[8];
    le_f64(b, x);
    put_bytes(b, 8);
}
static void put_str(const char *s)
{
    size_t n = strlen(s);
    put_u32((uint32_t)n);
    put_bytes(s, n);
}
