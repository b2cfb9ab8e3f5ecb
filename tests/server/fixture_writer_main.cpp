// server_fixture_writer DIR: writes the server tests' fixture dataset into DIR.
#include <iostream>

#include "dataset_fixture.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: server_fixture_writer DIR\n";
    return 2;
  }
  try {
    cfdtiles::test::write_fixture_dataset(argv[1]);
  } catch (const std::exception& e) {
    std::cerr << "server_fixture_writer: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
