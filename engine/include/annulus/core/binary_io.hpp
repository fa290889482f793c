#pragma once
// Little binary writer and reader for checkpoints: plain values, vectors of plain values, Eigen
// vectors and strings, in the machine's own byte order (a checkpoint is resumed by the same
// build on the same kind of machine; the header says which engine wrote it). The reader throws
// std::runtime_error when the data ends early or a size is implausible, never reads past the end.
#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace annulus::core {

class BinaryWriter {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod<std::uint64_t>(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }
  template <class Scalar, int Rows, int Cols>
  void eigen(const Eigen::Matrix<Scalar, Rows, Cols>& m) {
    pod<std::int64_t>(m.rows());
    pod<std::int64_t>(m.cols());
    bytes(m.data(), static_cast<std::size_t>(m.size()) * sizeof(Scalar));
  }
  template <class Scalar, int Rows, int Cols>
  void eigenVec(const std::vector<Eigen::Matrix<Scalar, Rows, Cols>>& v) {
    static_assert(Rows > 0 && Cols > 0, "fixed-size entries");
    pod<std::uint64_t>(v.size());
    for (const auto& m : v) bytes(m.data(), sizeof(Scalar) * Rows * Cols);
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    bytes(s.data(), s.size());
  }
  void bytes(const void* p, std::size_t n) {
    if (n > 0) buf_.append(static_cast<const char*>(p), n);
  }
  const std::string& data() const { return buf_; }

 private:
  std::string buf_;
};

class BinaryReader {
 public:
  BinaryReader(const char* data, std::size_t size) : p_(data), end_(data + size) {}
  template <class T>
  void pod(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
  template <class T>
  T get() {
    T v{};
    pod(v);
    return v;
  }
  template <class T>
  void vec(std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t n = count(sizeof(T));
    v.resize(n);
    bytes(v.data(), n * sizeof(T));
  }
  template <class Scalar, int Rows, int Cols>
  void eigen(Eigen::Matrix<Scalar, Rows, Cols>& m) {
    const auto rows = get<std::int64_t>(), cols = get<std::int64_t>();
    if (rows < 0 || cols < 0 || (Rows > 0 && rows != Rows) || (Cols > 0 && cols != Cols) ||
        static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) > left() / sizeof(Scalar))
      throw std::runtime_error("checkpoint data: bad matrix size");
    m.resize(rows, cols);
    bytes(m.data(), static_cast<std::size_t>(m.size()) * sizeof(Scalar));
  }
  template <class Scalar, int Rows, int Cols>
  void eigenVec(std::vector<Eigen::Matrix<Scalar, Rows, Cols>>& v) {
    const std::size_t n = count(sizeof(Scalar) * Rows * Cols);
    v.resize(n);
    for (auto& m : v) bytes(m.data(), sizeof(Scalar) * Rows * Cols);
  }
  void str(std::string& s) {
    const std::size_t n = count(1);
    s.assign(p_, n);
    p_ += n;
  }
  void bytes(void* out, std::size_t n) {
    if (n > left()) throw std::runtime_error("checkpoint data ends early");
    if (n == 0) return;  // an empty vector's data() may be null, which memcpy must not get
    std::memcpy(out, p_, n);
    p_ += n;
  }
  std::size_t left() const { return static_cast<std::size_t>(end_ - p_); }

 private:
  std::size_t count(std::size_t entryBytes) {
    const auto n = get<std::uint64_t>();
    if (entryBytes > 0 && n > left() / entryBytes)
      throw std::runtime_error("checkpoint data: bad length");
    return static_cast<std::size_t>(n);
  }
  const char* p_;
  const char* end_;
};

// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320) of a byte range.
std::uint32_t crc32(const void* data, std::size_t size);

}  // namespace annulus::core
