// Forwards argv to the command line; nothing else.
#include "ets/app/cli.h"

int main(int argc, char** argv) { return ets::run_cli(argc, argv); }
