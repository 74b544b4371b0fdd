#include "test_nodes.hpp"

namespace rgbdflow::test {
Collected& collected() {
  static Collected c;
  return c;
}
}  // namespace rgbdflow::test
