// The prepared-packing cache: one packing per (engine version, preparation text), the text
// naming every parameter the packing depends on (engine::preparation_text).
#include "engine/version.hpp"
#include "store/store_impl.hpp"

namespace granular::store {

std::optional<std::vector<std::byte>> Store::load_packing(const PackingKey& key) const {
  sqlite::Statement select(impl_->database,
                           "SELECT data FROM prepared_packings WHERE engine_version = ?1 AND preparation = ?2");
  select.bind_all(engine::kEngineVersion, key.preparation);
  if (!select.step()) return std::nullopt;
  return select.blob(0);
}

bool Store::save_packing(const PackingKey& key, std::span<const std::byte> data) {
  auto& db = impl_->database;
  sqlite::Transaction transaction(db);
  sqlite::Statement insert(db, R"sql(
INSERT OR IGNORE INTO prepared_packings (engine_version, preparation, data, created_at)
VALUES (?1, ?2, ?3, ?4)
)sql");
  insert.bind_all(engine::kEngineVersion, key.preparation, data, impl_->now()).run();
  const bool stored = db.changes() > 0;
  transaction.commit();
  return stored;
}

}  // namespace granular::store
