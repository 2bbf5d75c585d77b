#pragma once
// A stage's whole state as bytes, so that a walk carries across a restart of the process
// exactly: every filter, window and running sum as it was, bit for bit.
//
// Each stateful type lists its members once, in `template <class A> void visit_state(A& a)`,
// and that one list serves both directions: StateWriter reads the members, StateReader
// assigns them. What the type was built from (its settings) is not part of it: the reader
// fills an object made with the same settings. Buffers and vectors, all sized once by those
// settings, check their sizes, so that a state from other settings is refused.
//
// Not a file format: native byte order, no field names. A state is read back by the build
// that wrote it: the bytes end with a hash of the types visited, in order, so that a build
// whose lists of members differ refuses the state instead of reading it wrong.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <typeinfo>
#include <vector>

namespace pdr {

inline constexpr std::uint32_t kStateArchiveVersion = 1;

namespace state_archive {
template <class T>
concept Scalar = std::is_arithmetic_v<T> || std::is_enum_v<T>;
template <class T>
concept Optional = requires(T& x) {
  x.has_value();
  *x;
  x.reset();
};
template <class T>
concept Quaternion = requires(T& x) {
  x.coeffs();
};
template <class T>
concept FixedMatrix = requires(T& x) {
  T::SizeAtCompileTime;
  x.data();
}
&&(T::SizeAtCompileTime > 0);
template <class T>
concept Ring = requires(T& x) {
  x.capacity();
  x.front();
  x.pop_front();
};
template <class T>
concept Array = std::is_array_v<T> || requires {
  std::tuple_size<T>::value;
};
template <class T>
concept Vector = requires(T& x) {
  x.size();
  x.data();
  x.resize(0);
};
}  // namespace state_archive

// FNV-1a over the names of the types visited.
class TypeTrail {
 public:
  template <class T>
  void note() {
    for (const char* c = typeid(T).name(); *c; ++c) hash_ = (hash_ ^ static_cast<unsigned char>(*c)) * 1099511628211u;
  }
  std::uint64_t hash() const { return hash_; }

 private:
  std::uint64_t hash_ = 14695981039346656037u;
};

class StateWriter {
 public:
  StateWriter() { put(kStateArchiveVersion); }

  template <class... T>
  void operator()(const T&... items) {
    (put(items), ...);
  }

  std::string take() {
    const std::uint64_t trail = trail_.hash();
    put(trail);
    return std::move(bytes_);
  }

 private:
  template <class T>
  void put(const T& x) {
    using namespace state_archive;
    trail_.note<T>();
    if constexpr (Scalar<T>) {
      char raw[sizeof(T)];
      std::memcpy(raw, &x, sizeof(T));
      bytes_.append(raw, sizeof(T));
    } else if constexpr (std::is_same_v<T, std::string>) {
      put(static_cast<std::uint64_t>(x.size()));
      bytes_.append(x);
    } else if constexpr (Optional<T>) {
      put(x.has_value());
      if (x) put(*x);
    } else if constexpr (Quaternion<T>) {
      put(x.coeffs());
    } else if constexpr (FixedMatrix<T>) {
      for (Eigen::Index i = 0; i < x.size(); ++i) put(x.data()[i]);
    } else if constexpr (Ring<T>) {
      put(static_cast<std::uint64_t>(x.capacity()));
      put(static_cast<std::uint64_t>(x.size()));
      for (std::size_t i = 0; i < x.size(); ++i) put(x[i]);
    } else if constexpr (Array<T>) {
      for (const auto& item : x) put(item);
    } else if constexpr (Vector<T>) {
      put(static_cast<std::uint64_t>(x.size()));
      for (const auto& item : x) put(item);
    } else {
      // The writer only reads: the one list of members is a non-const function.
      const_cast<T&>(x).visit_state(*this);
    }
  }

  std::string bytes_;
  TypeTrail trail_;
};

class StateReader {
 public:
  /// Throws std::invalid_argument for a state of another archive version.
  explicit StateReader(std::string_view bytes) : bytes_(bytes) {
    std::uint32_t version = 0;
    get(version);
    if (version != kStateArchiveVersion) throw std::invalid_argument("pipeline state of another version");
  }

  template <class... T>
  void operator()(T&... items) {
    (get(items), ...);
  }

  /// Throws std::invalid_argument unless the state was of these very types, and every byte read.
  void finish() {
    const std::uint64_t want = trail_.hash();
    std::uint64_t trail = 0;
    get(trail);
    if (trail != want) throw std::invalid_argument("pipeline state of other types (another build)");
    if (offset_ != bytes_.size()) throw std::invalid_argument("pipeline state longer than its members");
  }

 private:
  template <class T>
  void get(T& x) {
    using namespace state_archive;
    trail_.note<T>();
    if constexpr (Scalar<T>) {
      if (bytes_.size() - offset_ < sizeof(T)) throw std::invalid_argument("pipeline state truncated");
      std::memcpy(&x, bytes_.data() + offset_, sizeof(T));
      offset_ += sizeof(T);
      if constexpr (std::is_same_v<T, bool>) {
        // Any other byte would be undefined behaviour as a bool.
        unsigned char raw = 0;
        std::memcpy(&raw, bytes_.data() + offset_ - 1, 1);
        if (raw > 1) throw std::invalid_argument("pipeline state: not a bool");
      }
    } else if constexpr (std::is_same_v<T, std::string>) {
      const auto n = count(1);
      x.assign(bytes_.substr(offset_, n));
      offset_ += n;
    } else if constexpr (Optional<T>) {
      bool present = false;
      get(present);
      if (!present) {
        x.reset();
      } else {
        // Not emplace(): clang takes a nested struct with member initialisers as not default
        // constructible inside its enclosing class, and optional's emplace() keeps that answer.
        typename T::value_type item{};
        get(item);
        x = std::move(item);
      }
    } else if constexpr (Quaternion<T>) {
      get(x.coeffs());
    } else if constexpr (FixedMatrix<T>) {
      for (Eigen::Index i = 0; i < x.size(); ++i) get(x.data()[i]);
    } else if constexpr (Ring<T>) {
      std::uint64_t capacity = 0;
      get(capacity);
      if (capacity != x.capacity()) throw std::invalid_argument("pipeline state from other buffer sizes");
      const auto n = count(1);
      if (n > capacity) throw std::invalid_argument("pipeline state: buffer over its capacity");
      x.clear();
      for (std::size_t i = 0; i < n; ++i) {
        std::remove_cvref_t<decltype(x[0])> item{};
        get(item);
        x.push_back(item);
      }
    } else if constexpr (Array<T>) {
      for (auto& item : x) get(item);
    } else if constexpr (Vector<T>) {
      if (count(1) != x.size()) throw std::invalid_argument("pipeline state from other buffer sizes");
      for (auto& item : x) get(item);
    } else {
      x.visit_state(*this);
    }
  }

  // An element count, checked against the bytes left (each element takes at least
  // `min_bytes`), so that a corrupt count cannot make the reader allocate without bound.
  std::size_t count(std::size_t min_bytes) {
    std::uint64_t n = 0;
    get(n);
    if (n > (bytes_.size() - offset_) / min_bytes) throw std::invalid_argument("pipeline state truncated");
    return static_cast<std::size_t>(n);
  }

  std::string_view bytes_;
  std::size_t offset_ = 0;
  TypeTrail trail_;
};

}  // namespace pdr
