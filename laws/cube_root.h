/* cube_root.h -- a cube root for the JKR contact radii (adhesion_jkr_paper.h,
 * adhesion_jkr.h), engine-free.
 */
#ifndef POWDERPACK_CUBE_ROOT_H
#define POWDERPACK_CUBE_ROOT_H

#include <cmath>
#include <cstdint>
#include <cstring>

namespace powderpack {

/* Cube root of x > 0 without libm's cbrt (frexp/ldexp calls: 16 % of the pair loop on a
 * settled bed, docs/performance.md).  Exponent/3 on the bit pattern gives a guess within
 * 3.2 %; two Halley steps y <- y (y^3 + 2x)/(2y^3 + x) (cubic convergence) bring the
 * relative error to 2.1e-5 and then 6.4e-15 (checked on 1e-290..1e290). */
inline double cbrt_positive(double x) {
  if (!(x > 1e-290 && x < 1e290)) return std::cbrt(x);    // outside the checked range
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits = bits / 3 + 0x2a9f789300000000ULL;
  double y;
  std::memcpy(&y, &bits, sizeof y);
  for (int k = 0; k < 2; k++) {
    const double y3 = y * y * y;
    y *= (y3 + x + x) / (y3 + y3 + x);    // ratio first: no overflow near 1e290
  }
  return y;
}

}    // namespace powderpack

#endif
