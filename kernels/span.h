#pragma once
// Span<T>: a non-owning (pointer, size) view, the C++17 stand-in for std::span used by every kernel.
// Kernels take inputs as Span<const T> and write outputs into caller-owned Span<T>.
#include <array>
#include <cstddef>
#include <type_traits>
#include <vector>

namespace bn::kernels {

template <class T>
class Span {
 public:
  using value_type = std::remove_cv_t<T>;

  constexpr Span() = default;
  constexpr Span(T* data, std::size_t size) : data_(data), size_(size) {}
  // From a vector (a const vector only gives a Span<const T>).
  template <class U, class = std::enable_if_t<std::is_same_v<const U, T> || std::is_same_v<U, T>>>
  Span(std::vector<U>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT: implicit by design
  template <class U, class = std::enable_if_t<std::is_same_v<const U, T>>>
  Span(const std::vector<U>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT: implicit by design
  template <class U, std::size_t N, class = std::enable_if_t<std::is_same_v<const U, T> || std::is_same_v<U, T>>>
  constexpr Span(std::array<U, N>& a) : data_(a.data()), size_(N) {}  // NOLINT: implicit by design
  // Span<T> -> Span<const T>.
  template <class U, class = std::enable_if_t<std::is_same_v<const U, T>>>
  constexpr Span(Span<U> other) : data_(other.data()), size_(other.size()) {}  // NOLINT: implicit by design

  constexpr T* data() const { return data_; }
  constexpr std::size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr T& operator[](std::size_t i) const { return data_[i]; }
  constexpr T* begin() const { return data_; }
  constexpr T* end() const { return data_ + size_; }
  constexpr Span first(std::size_t n) const { return Span(data_, n); }
  constexpr Span subspan(std::size_t offset, std::size_t n) const { return Span(data_ + offset, n); }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace bn::kernels
