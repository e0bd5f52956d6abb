#pragma once
// The store's exceptions. Every message names the file and says what to do.
#include <stdexcept>

namespace granular::store {

class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// The file is not a SQLite database, not a granular database, or of a newer schema.
class BadFileError : public StoreError {
 public:
  using StoreError::StoreError;
};
// The disk or the database engine failed, not the request: a full disk, an I/O error (a failed
// write or fsync), a lock held past busy_timeout, a file that became read-only. The same
// request may succeed later (HTTP 503); a run it interrupts is marked failed with this reason.
class UnavailableError : public StoreError {
 public:
  using StoreError::StoreError;
};
// A campaign or run id that does not exist (HTTP 404).
class NotFoundError : public StoreError {
 public:
  using StoreError::StoreError;
};
// The same campaign name with a different definition (HTTP 409).
class ConflictError : public StoreError {
 public:
  using StoreError::StoreError;
};

// An action the campaign's state does not allow (store/transitions.hpp), e.g. extending a
// cancelled campaign (HTTP 409 with the reason).
class TransitionError : public ConflictError {
 public:
  using ConflictError::ConflictError;
};

}  // namespace granular::store
