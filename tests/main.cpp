// Catch2 v2 entry point of ets_tests: the allocator policy of the ets binary (src/main.cpp),
// so that the tests run the kernels as the program does, then Catch's session.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "ets/memory.h"

int main(int argc, char* argv[]) {
  ets::keep_freed_memory();
  return Catch::Session().run(argc, argv);
}
