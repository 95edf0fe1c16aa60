// Words of the instructions: built from the train instructions only, so zero-shot instructions
// must be made of known words (new combinations, not new words). Torch-free.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace langground::trainer {

struct UnknownWordError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Vocabulary {
 public:
  static constexpr int64_t kPadding = 0;  // id 0 pads shorter instructions

  static Vocabulary from_instructions(const std::vector<std::string>& texts);
  static Vocabulary from_words(const std::vector<std::string>& words);

  // Lower-cased, whitespace-separated token ids. Throws UnknownWordError naming the word and
  // the instruction.
  std::vector<int64_t> encode(const std::string& text) const;
  int64_t size() const { return static_cast<int64_t>(words_.size()) + 1; }  // incl. padding
  const std::vector<std::string>& words() const { return words_; }

 private:
  std::vector<std::string> words_;  // id = index + 1
  std::map<std::string, int64_t> ids_;
};

std::vector<std::string> tokenize(const std::string& text);

}  // namespace langground::trainer
