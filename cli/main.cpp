#include <CLI/CLI.hpp>
int main(int argc, char** argv) {
  CLI::App app{"sca: self-collision avoidance for humanoids"};
  CLI11_PARSE(app, argc, argv);
  return 0;
}
