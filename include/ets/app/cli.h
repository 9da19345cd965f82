#pragma once
// The `ets` command line (CLI11): run, verify. Only this layer picks exit codes:
// 0 success, 1 a run that stopped short or a result that fails verification, 2 bad input.
namespace ets {

int run_cli(int argc, char** argv);

}  // namespace ets
