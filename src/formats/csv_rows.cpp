#include "formats/csv_rows.hpp"

#include <cstdlib>
#include <fstream>

#include "formats/atomic_file.hpp"

namespace winnow {

void drop_csv_rows_after(const std::string& path, double time) {
  std::ifstream in(path);
  std::string line, kept;
  for (bool header = true; std::getline(in, line); header = false) {
    if (!header && !(std::strtod(line.c_str(), nullptr) <= time * (1.0 + 1e-12))) break;
    kept += line + '\n';
  }
  in.close();
  write_file_atomically(path, kept, Durability::buffered);
}

}  // namespace winnow
