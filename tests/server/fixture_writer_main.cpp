// server_fixture_writer DIR [TIME ...]: writes the server tests' fixture dataset into DIR,
// with the times named (default one time, "0").
#include <iostream>
#include <string>
#include <vector>

#include "dataset_fixture.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: server_fixture_writer DIR [TIME ...]\n";
    return 2;
  }
  try {
    std::vector<std::string> times(argv + 2, argv + argc);
    if (times.empty()) times = {"0"};
    cfdtiles::test::write_fixture_dataset(argv[1], 1, 0, times);
  } catch (const std::exception& e) {
    std::cerr << "server_fixture_writer: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
