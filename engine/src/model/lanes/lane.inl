// The lane types are GCC vector extensions, in chunks of the instruction set's register width,
// so every operation below is one vector instruction per chunk, whatever the vectoriser would
// have made of a loop over an array. With plain arrays it left the motors' selects scalar (their
// divisions moved under per-lane branches), and at SSE2 every mask built from `?:`: step<4> at
// AVX2 took 1.8x the instructions it takes now (docs/performance.md, "The lane type"). Elementwise
// + - * / and the compares are IEEE operations per element, as in the scalar code. Chunks, not
// one vector of B lanes: GCC lowers compares and selects wider than a register lane by lane.
#if defined(__AVX512F__)
inline constexpr int kRegisterLanes = 8;
#elif defined(__AVX__)
inline constexpr int kRegisterLanes = 4;
#else
inline constexpr int kRegisterLanes = 2;
#endif

template <class T, int B>
struct Chunked {
  static constexpr int N = B < kRegisterLanes ? B : kRegisterLanes;  // lanes per chunk
  static constexpr int C = B / N;                                    // chunks
  typedef T V __attribute__((vector_size(8 * N)));
  V c[C];
  QUADMC_LANE T get(int i) const { return c[i / N][i % N]; }
  QUADMC_LANE void set(int i, T a) { c[i / N][i % N] = a; }
};
template <int B>
using Real = Chunked<double, B>;
template <int B>
using Mask = Chunked<long long, B>;  // lane mask: all ones or zero

// r.c[j] = f(a.c[j], ...) for every chunk.
#define QUADMC_CHUNKS(R, expr)                   \
  R r;                                           \
  for (int j = 0; j < r.C; ++j) r.c[j] = (expr); \
  return r

template <int B>
QUADMC_LANE Real<B> bc(double a) {
  Real<B> r;
  for (int i = 0; i < B; ++i) r.set(i, a);
  return r;
}

#define QUADMC_BINARY(op)                                               \
  template <int B>                                                      \
  QUADMC_LANE Real<B> operator op(const Real<B>& a, const Real<B>& b) { \
    QUADMC_CHUNKS(Real<B>, a.c[j] op b.c[j]);                           \
  }                                                                     \
  template <int B>                                                      \
  QUADMC_LANE Real<B> operator op(double a, const Real<B>& b) {         \
    return bc<B>(a) op b;                                               \
  }                                                                     \
  template <int B>                                                      \
  QUADMC_LANE Real<B> operator op(const Real<B>& a, double b) {         \
    return a op bc<B>(b);                                               \
  }
QUADMC_BINARY(+)
QUADMC_BINARY(-)
QUADMC_BINARY(*)
QUADMC_BINARY(/)
#undef QUADMC_BINARY

// A compare of vectors gives -1 (all ones) or 0 per element, as a vector of long long.
#define QUADMC_COMPARE(name, op)                                 \
  template <int B>                                               \
  QUADMC_LANE Mask<B> name(const Real<B>& a, const Real<B>& b) { \
    QUADMC_CHUNKS(Mask<B>, a.c[j] op b.c[j]);                    \
  }                                                              \
  template <int B>                                               \
  QUADMC_LANE Mask<B> name(const Real<B>& a, double b) {         \
    return name(a, bc<B>(b));                                    \
  }
QUADMC_COMPARE(lt, <)
QUADMC_COMPARE(le, <=)
QUADMC_COMPARE(gt, >)
QUADMC_COMPARE(ge, >=)
QUADMC_COMPARE(eq, ==)
#undef QUADMC_COMPARE

template <int B>
QUADMC_LANE Mask<B> operator&(const Mask<B>& a, const Mask<B>& b) {
  QUADMC_CHUNKS(Mask<B>, a.c[j] & b.c[j]);
}
template <int B>
QUADMC_LANE Mask<B> operator|(const Mask<B>& a, const Mask<B>& b) {
  QUADMC_CHUNKS(Mask<B>, a.c[j] | b.c[j]);
}
template <int B>
QUADMC_LANE Mask<B> operator~(const Mask<B>& a) {
  QUADMC_CHUNKS(Mask<B>, ~a.c[j]);
}

template <int B>
QUADMC_LANE Real<B> operator-(const Real<B>& a) {
  QUADMC_CHUNKS(Real<B>, -a.c[j]);
}

// The bits of a lane vector as 64-bit integers, and back.
template <int B>
QUADMC_LANE Mask<B> bits(const Real<B>& a) {
  QUADMC_CHUNKS(Mask<B>, reinterpret_cast<typename Mask<B>::V>(a.c[j]));
}
template <int B>
QUADMC_LANE Real<B> from_bits(const Mask<B>& b) {
  QUADMC_CHUNKS(Real<B>, reinterpret_cast<typename Real<B>::V>(b.c[j]));
}

// m ? a : b, lane by lane, by bit masks: both sides are always computed and no lane branches.
template <int B>
QUADMC_LANE Real<B> sel(const Mask<B>& m, const Real<B>& a, const Real<B>& b) {
  return from_bits<B>((bits(a) & m) | (bits(b) & ~m));
}
template <int B>
QUADMC_LANE Real<B> sel(const Mask<B>& m, double a, const Real<B>& b) {
  return sel(m, bc<B>(a), b);
}

// sqrt per lane, correctly rounded (-fno-math-errno: sqrtpd, no call).
template <int B>
QUADMC_LANE Real<B> sqrt(const Real<B>& a) {
  Real<B> r;
  for (int i = 0; i < B; ++i) r.set(i, __builtin_sqrt(a.get(i)));
  return r;
}
// fabs per lane: the sign bit cleared.
template <int B>
QUADMC_LANE Real<B> abs(const Real<B>& a) {
  Mask<B> magnitude;
  for (int i = 0; i < B; ++i) magnitude.set(i, 0x7fffffffffffffffLL);
  return from_bits<B>(bits(a) & magnitude);
}

// std::max(a, 0.0) and std::min(a, 1.0) as libstdc++ writes them: (a < b) ? b : a, (b < a) ? b : a.
template <int B>
QUADMC_LANE Real<B> max0(const Real<B>& a) {
  return sel(lt(a, 0.0), 0.0, a);
}
template <int B>
QUADMC_LANE Real<B> min1(const Real<B>& a) {
  return sel(lt(bc<B>(1.0), a), 1.0, a);
}
// std::clamp(a, 0.0, hi): (a < 0) ? 0 : (hi < a) ? hi : a.
template <int B>
QUADMC_LANE Real<B> clamp0(const Real<B>& a, const Real<B>& hi) {
  return sel(lt(a, 0.0), 0.0, sel(lt(hi, a), hi, a));
}

template <int B>
QUADMC_LANE void load(const double* p, Real<B>& a) {
  __builtin_memcpy(a.c, p, sizeof a.c);
}
template <int B>
QUADMC_LANE void store(double* p, const Real<B>& a) {
  __builtin_memcpy(p, a.c, sizeof a.c);
}
