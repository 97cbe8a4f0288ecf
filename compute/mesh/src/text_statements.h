// A pass over a text mesh file (OBJ, ASCII STL) that sees each line's first
// word and how many words the line has, reading in fixed-size blocks, so a
// hostile file of one endless line costs no more memory than a short one.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string_view>

namespace lungstream::mesh {

// Calls `statement(first_word, words)` for every line with a word on it;
// first words longer than 15 characters are cut there. Returns false when the
// file could not be read.
bool for_each_statement(const std::filesystem::path& path,
                        const std::function<void(std::string_view, std::size_t)>& statement);

}  // namespace lungstream::mesh
