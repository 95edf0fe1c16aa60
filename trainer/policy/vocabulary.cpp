#include "trainer/policy/vocabulary.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <sstream>

namespace langground::trainer {

std::vector<std::string> tokenize(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string w;
  while (in >> w) {
    std::transform(w.begin(), w.end(), w.begin(), [](unsigned char c) { return std::tolower(c); });
    out.push_back(w);
  }
  return out;
}

Vocabulary Vocabulary::from_words(const std::vector<std::string>& words) {
  Vocabulary v;
  for (const std::string& w : words) {
    if (v.ids_.count(w)) continue;
    v.words_.push_back(w);
    v.ids_[w] = static_cast<int64_t>(v.words_.size());
  }
  return v;
}

Vocabulary Vocabulary::from_instructions(const std::vector<std::string>& texts) {
  std::set<std::string> words;  // sorted: ids do not depend on instruction order
  for (const std::string& t : texts)
    for (const std::string& w : tokenize(t)) words.insert(w);
  return from_words(std::vector<std::string>(words.begin(), words.end()));
}

std::vector<int64_t> Vocabulary::encode(const std::string& text) const {
  std::vector<int64_t> ids;
  for (const std::string& w : tokenize(text)) {
    auto it = ids_.find(w);
    if (it == ids_.end())
      throw UnknownWordError("instruction '" + text + "' has the word '" + w +
                             "', which is not in the vocabulary of the train instructions (" +
                             std::to_string(words_.size()) + " words)");
    ids.push_back(it->second);
  }
  if (ids.empty()) throw UnknownWordError("empty instruction");
  return ids;
}

}  // namespace langground::trainer
