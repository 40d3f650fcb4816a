// The named-counter registry: every counter the runtime keeps, under one name each. The loop,
// the scheduler and the tactor thread keep plain uint64_t fields (cheap to bump on the hot
// path); a table beside each struct names its fields once, and the summaries of `run` and
// `bench` (summary.h) and the tests read counters by those names.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace fs::firmware {

// One field of a counter struct and the name it has in every summary.
template <typename Counters>
struct CounterField {
  std::string_view name;
  uint64_t Counters::*member;
};

struct NamedCounter {
  std::string_view name;
  const uint64_t* value = nullptr;  // read when the summary is written
};

class CounterRegistry {
 public:
  static constexpr size_t kCapacity = 64;

  // `value` must outlive the registry. False (and nothing added) when the name is taken or the
  // registry is full: two counters under one name would make a summary lie about one of them.
  bool Add(std::string_view name, const uint64_t* value) {
    if (size_ == kCapacity || Find(name) != nullptr) return false;
    entries_[size_++] = {name, value};
    return true;
  }

  // Every field of `counters` under its table name; false if any name was refused.
  template <typename Counters, size_t N>
  bool AddAll(const Counters& counters, const std::array<CounterField<Counters>, N>& fields) {
    bool all = true;
    for (const CounterField<Counters>& f : fields) all &= Add(f.name, &(counters.*f.member));
    return all;
  }

  std::optional<uint64_t> Value(std::string_view name) const {
    const NamedCounter* c = Find(name);
    if (c == nullptr) return std::nullopt;
    return *c->value;
  }
  std::span<const NamedCounter> entries() const { return {entries_.data(), size_}; }

 private:
  const NamedCounter* Find(std::string_view name) const {
    for (size_t i = 0; i < size_; ++i) {
      if (entries_[i].name == name) return &entries_[i];
    }
    return nullptr;
  }

  std::array<NamedCounter, kCapacity> entries_{};
  size_t size_ = 0;
};

// A counter struct made only of uint64_t fields has exactly `fields` of them: adding a counter
// without naming it fails to compile at the static_assert beside its table.
template <typename Counters, size_t N>
constexpr bool NamesEveryField(const std::array<CounterField<Counters>, N>&) {
  return N * sizeof(uint64_t) == sizeof(Counters);
}

}  // namespace fs::firmware
