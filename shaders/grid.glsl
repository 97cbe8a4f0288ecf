// The codec's quantizer (compute/codec, quantize) for one coordinate:
// q = round((double(p) - origin) / step) in double precision, halves away
// from zero like std::round. Returns false for a value outside int32 (or not
// finite), which the caller flags instead of writing a wrong integer.

// The exact path. The quotient is first taken as a product with 1/step, which
// differs from the division by a few ulps at most; only when that lands within
// 1e-6 of a half-integer, where the rounding could differ, is the division done.
bool grid_round_double(float p, double origin, double step, double inverse_step, out int q) {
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

// Double arithmetic is slow on many GPUs and on lavapipe, so a float estimate
// comes first. b = (p - float(origin)) * float(1/step) carries four roundings
// of at most 2^-24 relative each, so it lies within (|b| + |origin/step|) *
// 2^-22 of the double quotient; the bound below is twice that. When no half
// step lies within the bound of b, b and the double quotient round to the same
// integer. Near a half step, or for anything not finite, the exact path
// decides; past 2^20 steps the bound exceeds half a step, so large values
// always take it.
bool grid_round(float p, double origin, double step, double inverse_step, out int q) {
  const float origin_f = float(origin), inverse_f = float(inverse_step);
  precise float b = (p - origin_f) * inverse_f;
  precise float bound = (abs(b) + abs(origin_f * inverse_f) + 1.0) * (1.0 / 2097152.0);  // 2^-21
  precise float r = trunc(b);
  precise float fraction = abs(b - r);  // exact: b and r share their high bits
  if (abs(fraction - 0.5) > bound) {
    if (fraction > 0.5) r += sign(b);
    q = int(r);
    return true;
  }
  return grid_round_double(p, origin, step, inverse_step, q);
}
