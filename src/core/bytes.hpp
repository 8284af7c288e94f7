#pragma once
// Plain binary encoding of numbers, arrays and strings, for checkpoints and the blocks
// in them (each observer's saved sums). Little-endian as the machine stores them: a
// checkpoint is read back on the kind of machine that wrote it.
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/errors.hpp"

namespace granseg {

class ByteWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void put_vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_str(std::string_view s) {
    put<std::uint64_t>(s.size());
    out_ += s;
  }
  const std::string& bytes() const { return out_; }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

// Reads what a ByteWriter wrote; anything short or inconsistent is an InputError
// "LABEL: why".
class ByteReader {
 public:
  ByteReader(std::string_view bytes, std::string label) : bytes_(bytes), label_(std::move(label)) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    need(sizeof(T));
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  // An array; with `expect` its length must be that.
  template <class T>
  std::vector<T> get_vec(std::uint64_t expect = UINT64_MAX) {
    const auto n = get<std::uint64_t>();
    if (expect != UINT64_MAX && n != expect) fail(std::to_string(n) + " entries in an array of " + std::to_string(expect));
    if (n > (bytes_.size() - pos_) / sizeof(T)) fail("truncated");
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), bytes_.data() + pos_, n * sizeof(T));  // an empty v's data() may be null
    pos_ += n * sizeof(T);
    return v;
  }
  std::string get_str() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(bytes_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  bool done() const { return pos_ == bytes_.size(); }
  [[noreturn]] void fail(const std::string& why) const { throw InputError(label_ + ": " + why); }

 private:
  void need(std::uint64_t n) const {
    if (n > bytes_.size() - pos_) fail("truncated");
  }
  std::string_view bytes_;
  std::size_t pos_ = 0;
  std::string label_;
};

// Arrays saved one after another, and read back into arrays that must keep their lengths
// (the sums of an observer whose bins the config fixes): InputError "LABEL: why" otherwise.
template <class... T>
std::string save_arrays(const std::vector<T>&... arrays) {
  ByteWriter w;
  (w.put_vec(arrays), ...);
  return w.take();
}
template <class... T>
void restore_arrays(std::string_view bytes, const std::string& label, std::vector<T>&... arrays) {
  ByteReader r(bytes, label);
  ((arrays = r.template get_vec<T>(arrays.size())), ...);
  if (!r.done()) r.fail("trailing bytes");
}

}  // namespace granseg
