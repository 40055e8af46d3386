# engine: pure computation (solar position, irradiance components, meshes, visibility, dose).
add_library(uvdose_engine
  common/time.cpp
  solar/spa.cpp
  solar/delta_t.cpp
)
target_include_directories(uvdose_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uvdose_engine PUBLIC date::date date::date-tz Threads::Threads)
