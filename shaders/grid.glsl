// The codec's quantizer (compute/codec, quantize) for one coordinate:
// q = round((double(p) - origin) / step) in double precision, halves away
// from zero like std::round. Returns false for a value outside int32 (or not
// finite), which the caller flags instead of writing a wrong integer.
// The quotient is first taken as a product with 1/step, which differs from
// the division by a few ulps at most; only when that lands within 1e-6 of a
// half-integer, where the rounding could differ, is the division done.
bool grid_round(float p, double origin, double step, double inverse_step, out int q) {
  precise double offset = double(p) - origin;
  precise double x = offset * inverse_step;
  if (abs(abs(x - trunc(x)) - 0.5LF) < 1e-6LF) x = offset / step;
  precise double r = trunc(x);
  if (abs(x - r) >= 0.5LF) r += sign(x);  // x - r is exact
  q = 0;
  if (!(r >= -2147483648.0LF && r <= 2147483647.0LF)) return false;
  q = int(r);
  return true;
}
