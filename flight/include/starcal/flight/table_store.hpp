// Double-buffered table holder in the manner of NASA cFE Table Services:
// a load decodes and validates into the INACTIVE slot; activate() switches
// the active index with one atomic store, so a reader never sees a half
// table and a failed load leaves the active table exactly as it was.
// verify() is the scrub: it recomputes the checksum (scrub_sum.hpp) of the
// active slot's DECODED content and compares it with the value recorded when
// that slot was loaded, catching upsets in the RAM the corrector actually reads.
//
// Concurrency contract (documented choice):
//   * One writer: load(), activate(), load_and_activate() and verify() are
//     called from one task (the table manager), never concurrently.
//   * Any number of readers, in any task or interrupt: acquire() returns a
//     Reader guard that pins its slot (a per-slot reader count) for as long
//     as it lives; correct with `*reader.table()`; acquire once per frame,
//     not per star.
//   * A load never overwrites a pinned slot: after one activation the old
//     table may still be in use by a reader that started before the switch;
//     a second load that would reuse that slot returns kSlotBusy (nothing is
//     touched) and the writer retries later. acquire() re-checks the active
//     index after pinning and retries a bounded number of times
//     (kAcquireAttempts), so a reader that pins a slot just as it is
//     deactivated backs off instead of reading a slot being rewritten.
//     With sequentially consistent atomics: if the reader's re-check sees
//     slot s still active, its pin precedes the switch away from s, which
//     precedes the writer's reader-count check of s, so the writer sees it.
//   std::atomic<std::uint32_t> / <std::int32_t> must be lock-free on the
//   target (static_assert below); on Cortex-M3 (LDREX/STREX) and PowerPC
//   (lwarx/stwcx.) they are.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "starcal/common/status.hpp"
#include "starcal/flight/coefficient_table.hpp"
#include "starcal/flight/table_decoder.hpp"
#include "starcal/flight/table_identity.hpp"

namespace starcal::flight {

/// Test-only access to a store's active decoded table, to simulate a RAM
/// upset for verify(). Only declared here (TableStore befriends it); it is
/// defined at the end of this header where STARCAL_FAULT_INJECTION is
/// defined, which only the test targets do (tests/CMakeLists.txt), so flight
/// code that names it does not compile.
struct TableStoreFaultInjection;

template <typename Scalar, std::size_t MaxNx, std::size_t MaxNy>
class TableStore {
 public:
  using Table = CoefficientTable<Scalar, MaxNx, MaxNy>;
  static constexpr int kAcquireAttempts = 4;

  class Reader {
   public:
    Reader() = default;
    Reader(const Reader&) = delete;
    Reader& operator=(const Reader&) = delete;
    Reader(Reader&& o) noexcept : table_(o.table_), count_(o.count_) {
      o.table_ = nullptr;
      o.count_ = nullptr;
    }
    Reader& operator=(Reader&&) = delete;
    ~Reader() { release(); }
    /// Unpins early (idempotent).
    void release() {
      if (count_ != nullptr) count_->fetch_sub(1u);
      count_ = nullptr;
      table_ = nullptr;
    }
    /// The pinned table, or nullptr when there was no active table.
    const Table* table() const { return table_; }
    explicit operator bool() const { return table_ != nullptr; }

   private:
    friend class TableStore;
    Reader(const Table* t, std::atomic<std::uint32_t>* c) : table_(t), count_(c) {}
    const Table* table_ = nullptr;
    std::atomic<std::uint32_t>* count_ = nullptr;
  };

  TableStore() = default;
  TableStore(const TableStore&) = delete;
  TableStore& operator=(const TableStore&) = delete;

  /// Decodes and validates into the inactive slot; on kOk the table is
  /// pending until activate(). On failure the active table is untouched and
  /// nothing is pending.
  common::TableStatus load(const std::uint8_t* bytes, std::size_t len) {
    const std::int32_t active = active_.load() - 1;  // -1: none
    const std::int32_t target = active == 0 ? 1 : 0;
    Slot& s = slots_[target];
    pending_ = 0;
    s.valid = false;
    if (s.readers.load() != 0u) return common::TableStatus::kSlotBusy;
    const common::TableStatus st = decode_table(bytes, len, s.table);
    if (st != common::TableStatus::kOk) return st;
    s.decoded_sum = decoded_checksum(s.table);
    s.valid = true;
    pending_ = target + 1;
    return common::TableStatus::kOk;
  }

  /// Makes the pending table active (one atomic store).
  common::TableStatus activate() {
    if (pending_ <= 0 || !slots_[pending_ - 1].valid) return common::TableStatus::kNothingToActivate;
    // The activation number travels with the slot, written before the switch
    // publishes it (the slot is inactive, so no reader is looking at it).
    const std::int32_t a = active_.load();
    const std::uint16_t before = a > 0 ? slots_[a - 1].activation : std::uint16_t{0};
    slots_[pending_ - 1].activation = static_cast<std::uint16_t>(before + 1u);
    active_.store(pending_);
    pending_ = 0;
    return common::TableStatus::kOk;
  }

  common::TableStatus load_and_activate(const std::uint8_t* bytes, std::size_t len) {
    const common::TableStatus st = load(bytes, len);
    return st == common::TableStatus::kOk ? activate() : st;
  }

  /// Scrub: kOk when the active table's decoded content still has the
  /// checksum it had when loaded; kBadCrc on an upset (the caller reloads the table).
  common::TableStatus verify() const {
    const std::int32_t active = active_.load() - 1;
    if (active < 0) return common::TableStatus::kNoActiveTable;
    const Slot& s = slots_[active];
    return decoded_checksum(s.table) == s.decoded_sum ? common::TableStatus::kOk : common::TableStatus::kBadCrc;
  }

  bool has_active() const { return active_.load() > 0; }

  /// The active table's identity (table_identity.hpp) with its slot and the
  /// store's activation count, read under a pin (any task); kNoActiveTable,
  /// `out` unchanged, when there is none.
  common::TableStatus identity(TableIdentity& out) const {
    const Reader r = acquire();
    if (r.table() == nullptr) return common::TableStatus::kNoActiveTable;
    TableIdentity id = detail::identity_of(*r.table());
    const std::uint8_t slot = r.table() == &slots_[1].table ? 1u : 0u;
    id.slot = slot;
    id.activations = slots_[slot].activation;
    out = id;
    return common::TableStatus::kOk;
  }

  /// Pins the active table for reading (bounded retry, see the header).
  Reader acquire() const {
    for (int attempt = 0; attempt < kAcquireAttempts; ++attempt) {
      const std::int32_t a = active_.load();
      if (a <= 0) return Reader{};
      Slot& s = slots_[a - 1];
      s.readers.fetch_add(1u);
      if (active_.load() == a) return Reader(&s.table, &s.readers);
      s.readers.fetch_sub(1u);
    }
    return Reader{};
  }

  /// The active table for a caller that owns the store exclusively (single
  /// task, or the writer itself); nullptr when none. Readers in other tasks
  /// use acquire().
  const Table* active_unguarded() const {
    const std::int32_t a = active_.load();
    return a <= 0 ? nullptr : &slots_[a - 1].table;
  }

 private:
  friend struct TableStoreFaultInjection;

  struct Slot {
    Table table{};
    ScrubSum decoded_sum{};
    bool valid = false;
    std::uint16_t activation = 0;  ///< the store's activation count when this slot became active (in valid's padding)
    mutable std::atomic<std::uint32_t> readers{0u};
  };
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free, "reader counts must be lock-free");
  static_assert(std::atomic<std::int32_t>::is_always_lock_free, "the active index must be lock-free");

  // Everything starts as zero, so a static TableStore lives in .bss (no
  // initialised copy in flash). active_/pending_: 0 = none, k = slot k-1.
  mutable Slot slots_[2];
  std::atomic<std::int32_t> active_{0};
  std::int32_t pending_ = 0;  // writer-only
};

#ifdef STARCAL_FAULT_INJECTION
struct TableStoreFaultInjection {
  /// The active slot's decoded table, writable; nullptr when none.
  template <typename Scalar, std::size_t MaxNx, std::size_t MaxNy>
  static CoefficientTable<Scalar, MaxNx, MaxNy>* active_table(TableStore<Scalar, MaxNx, MaxNy>& store) {
    const std::int32_t a = store.active_.load();
    return a <= 0 ? nullptr : &store.slots_[a - 1].table;
  }
};
#endif

}  // namespace starcal::flight
