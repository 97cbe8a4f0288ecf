// The ctest fixture security_test_pki: the test PKI, made afresh once per run.
#include <exception>
#include <iostream>

#include "pki.h"

int main() {
  try {
    lungstream::testing::remake_test_pki();
  } catch (const std::exception& e) {
    std::cerr << "make_test_pki: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
