// A client of an embedded server (loopback only) on a DDS domain of this test process's own, so
// test binaries running side by side never share one.
#pragma once

#include <unistd.h>

#include <memory>

#include "trainer/connection.h"

namespace langground::trainer::testing {

inline std::unique_ptr<Client> connect_embedded_for_test() {
  ConnectionOptions o;
  o.embedded = true;  // domain -1: a reserved private one, as a trainer gets
  return connect(o);
}

}  // namespace langground::trainer::testing
