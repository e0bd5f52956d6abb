// The prepared-packing cache: one packing per preparation text (engine version and every
// parameter the preparation reads).
#include "store/store_impl.hpp"

namespace granular::store {

std::optional<std::vector<std::byte>> Store::load_packing(const PackingKey& key) const {
  sqlite::Statement select(impl_->database, "SELECT data FROM packings WHERE preparation = ?1");
  select.bind_all(key.preparation);
  if (!select.step()) return std::nullopt;
  return select.blob(0);
}

bool Store::save_packing(const PackingKey& key, std::span<const std::byte> data) {
  auto& db = impl_->database;
  sqlite::Transaction transaction(db);
  sqlite::Statement insert(db, R"sql(
INSERT OR IGNORE INTO packings (preparation, data, created_at) VALUES (?1, ?2, ?3)
)sql");
  insert.bind_all(key.preparation, data, impl_->now()).run();
  const bool stored = db.changes() > 0;
  transaction.commit();
  return stored;
}

}  // namespace granular::store
