# store: the station database (SQLite: minutes, daily doses, engine states, outbox), the minute
# journal of an unwritable database, and the stored minute read back into the one pipeline (the
# minute row, the replay of a stored day). Shared by uvdosed and the uvdose command.
find_package(SQLite3 REQUIRED)
add_library(uvdose_store STATIC
  sqlite.cpp
  store.cpp
  backup_rotation.cpp
  minute_journal.cpp
  minute_row.cpp
  day_replay.cpp
)
target_include_directories(uvdose_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvdose_store PUBLIC uvdose_engine SQLite::SQLite3 spdlog::spdlog fmt::fmt Threads::Threads)
uvdose_precompile(uvdose_store <spdlog/spdlog.h> <fmt/format.h>)
