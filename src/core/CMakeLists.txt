# The engine: a static library with no Lua dependency.
add_library(avashear STATIC
  status.c
  numeric.c
  rheology.c
  norem.c
  mu_i.c
  custom.c
  rke.c
  rke_balance.c
  rke_diffusive.c
  profile.c
  calibrate.c
  fit.c
  column.c
  batch.c
)
target_include_directories(avashear PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# ava_solve_many (batch.c) runs on POSIX threads.
find_package(Threads REQUIRED)
target_link_libraries(avashear PUBLIC GSL::gsl Threads::Threads m)
# The Lua module links this archive into a shared object.
set_target_properties(avashear PROPERTIES POSITION_INDEPENDENT_CODE ON)
install(TARGETS avashear ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
