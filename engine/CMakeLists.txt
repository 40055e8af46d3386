# engine: pure computation (solar position, irradiance components, meshes, visibility, dose).
add_library(uvdose_engine
  common/time.cpp
  solar/spa.cpp
  solar/delta_t.cpp
)
target_include_directories(uvdose_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvdose_engine PUBLIC date::date date::date-tz Threads::Threads)

# Dose side of the exposure engine: irradiance components from measurements, activity profiles
# (TOML), dose accumulation and its state, and the per-minute profile step.
target_sources(uvdose_engine PRIVATE
  sky/derive.cpp
  profile/profile.cpp
  dose/accumulator.cpp
  exposure/profile_exposure.cpp
)
target_link_libraries(uvdose_engine PUBLIC tomlplusplus::tomlplusplus)
