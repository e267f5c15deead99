#include "common/base/run_record.hpp"

#include <sys/mman.h>

#include <cstdint>
#include <new>
#include <stdexcept>

namespace auvsim {
namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kLargeBlock = std::size_t{1} << 20;

std::size_t RoundUp(std::size_t bytes, std::size_t to) { return (bytes + to - 1) / to * to; }

}  // namespace

void* AllocateLargeBlock(std::size_t bytes) {
  if (bytes < kLargeBlock) return ::operator new(bytes);
  // Map one huge page more than needed and unmap what lies before the first huge-page
  // boundary and after the block: mmap itself only aligns to 4 KiB.
  const std::size_t size = RoundUp(bytes, kHugePage);
  void* mapped =
      mmap(nullptr, size + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (mapped == MAP_FAILED) throw std::bad_alloc();
  const auto start = reinterpret_cast<std::uintptr_t>(mapped);
  const std::uintptr_t aligned = RoundUp(start, kHugePage);
  if (aligned > start) munmap(mapped, aligned - start);
  munmap(reinterpret_cast<void*>(aligned + size), kHugePage - (aligned - start));
  void* block = reinterpret_cast<void*>(aligned);
  madvise(block, size, MADV_HUGEPAGE);  // only advice: without it the block still works
  return block;
}

void FreeLargeBlock(void* p, std::size_t bytes) noexcept {
  if (bytes < kLargeBlock) {
    ::operator delete(p);
  } else {
    munmap(p, RoundUp(bytes, kHugePage));
  }
}

void TruthRows::reserve(std::size_t samples) {
  if (width_ == 0) {
    reserved_ = samples;
  } else {
    cells_.reserve(samples * width_);
  }
}

void TruthRows::push_back(std::span<const TruthRow> row) {
  if (samples_ == 0) {
    width_ = row.size();
    cells_.reserve(reserved_ * width_);
  } else if (row.size() != width_) {
    throw std::invalid_argument("TruthRows: a row of " + std::to_string(row.size()) +
                                " vehicles after rows of " + std::to_string(width_));
  }
  cells_.insert(cells_.end(), row.begin(), row.end());
  ++samples_;
}

}  // namespace auvsim
