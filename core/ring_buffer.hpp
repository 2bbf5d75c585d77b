#pragma once
// Fixed-capacity FIFO: storage is allocated once, at construction; push_back never allocates.
// When full, push_back overwrites the oldest element (bounded memory for live streams).

#include <cstddef>
#include <vector>

namespace pdr {

template <class T>
class RingBuffer {
 public:
  explicit RingBuffer(std::size_t capacity = 0) : items_(capacity) {}

  std::size_t capacity() const { return items_.size(); }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == items_.size(); }

  /// Appends `item`. Returns false when the buffer was full and its oldest element was
  /// overwritten (or, with capacity 0, when nothing could be stored).
  bool push_back(const T& item) {
    if (items_.empty()) return false;
    const bool had_room = !full();
    items_[(head_ + size_) % items_.size()] = item;
    if (had_room) {
      ++size_;
    } else {
      head_ = (head_ + 1) % items_.size();
    }
    return had_room;
  }

  /// Oldest (index 0) to newest (size() - 1). Precondition: index < size().
  T& operator[](std::size_t index) { return items_[(head_ + index) % items_.size()]; }
  const T& operator[](std::size_t index) const { return items_[(head_ + index) % items_.size()]; }
  T& front() { return (*this)[0]; }
  const T& front() const { return (*this)[0]; }
  T& back() { return (*this)[size_ - 1]; }
  const T& back() const { return (*this)[size_ - 1]; }

  /// Precondition: !empty().
  void pop_front() {
    head_ = (head_ + 1) % items_.size();
    --size_;
  }
  void clear() { head_ = size_ = 0; }

 private:
  std::vector<T> items_;
  std::size_t head_ = 0;  // index of the oldest element
  std::size_t size_ = 0;
};

}  // namespace pdr
