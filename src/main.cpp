// Sets the allocator policy, then forwards argv to the command line; nothing else.
#include "ets/app/cli.h"
#include "ets/memory.h"

int main(int argc, char** argv) {
  ets::keep_freed_memory();
  return ets::run_cli(argc, argv);
}
