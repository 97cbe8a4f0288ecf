// Counting the statements of a text mesh file block by block.
#include "text_statements.h"

#include <array>
#include <fstream>
#include <string>
#include <vector>

namespace lungstream::mesh {

bool for_each_statement(const std::filesystem::path& path,
                        const std::function<void(std::string_view, std::size_t)>& statement) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  constexpr std::size_t kFirstWordChars = 15;
  std::string first_word;
  std::size_t words = 0;
  bool in_word = false;
  std::vector<char> block(std::size_t{1} << 20);
  auto end_line = [&] {
    if (words > 0) statement(first_word, words);
    first_word.clear();
    words = 0;
    in_word = false;
  };
  while (in) {
    in.read(block.data(), std::streamsize(block.size()));
    const auto got = std::size_t(in.gcount());
    for (std::size_t i = 0; i < got; ++i) {
      const char c = block[i];
      if (c == '\n' || c == '\r') {
        end_line();
      } else if (c == ' ' || c == '\t' || c == '\f' || c == '\v') {
        in_word = false;
      } else {
        if (!in_word) ++words;
        in_word = true;
        if (words == 1 && first_word.size() < kFirstWordChars) first_word += c;
      }
    }
  }
  end_line();
  return !in.bad();
}

}  // namespace lungstream::mesh
