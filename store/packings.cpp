// The prepared-packing cache: one packing per (engine version, grains, height, polydispersity,
// S, μp, seed, restitution, k_t/k_n).
#include "engine/version.hpp"
#include "store/store_impl.hpp"

namespace granular::store {

std::optional<std::vector<std::byte>> Store::load_packing(const PackingKey& key) const {
  sqlite::Statement select(impl_->database, R"sql(
SELECT data FROM packings
WHERE engine_version = ?1 AND grains = ?2 AND height = ?3 AND polydispersity = ?4 AND S = ?5
  AND mu_p = ?6 AND seed = ?7 AND restitution = ?8 AND kt_over_kn = ?9
)sql");
  select.bind_all(engine::kEngineVersion, key.grains, key.height, key.polydispersity,
                  key.stiffness, key.friction, static_cast<std::int64_t>(key.seed),
                  key.restitution, key.kt_over_kn);
  if (!select.step()) return std::nullopt;
  return select.blob(0);
}

bool Store::save_packing(const PackingKey& key, std::span<const std::byte> data) {
  auto& db = impl_->database;
  sqlite::Transaction transaction(db);
  sqlite::Statement insert(db, R"sql(
INSERT OR IGNORE INTO packings (engine_version, grains, height, polydispersity, S, mu_p, seed,
                                restitution, kt_over_kn, data, created_at)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)
)sql");
  insert.bind_all(engine::kEngineVersion, key.grains, key.height, key.polydispersity,
                  key.stiffness, key.friction, static_cast<std::int64_t>(key.seed),
                  key.restitution, key.kt_over_kn, data, impl_->now())
      .run();
  const bool stored = db.changes() > 0;
  transaction.commit();
  return stored;
}

}  // namespace granular::store
