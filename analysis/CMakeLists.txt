# The campaign's analysis: fits of mu(I) and its companions, the crossovers of the phase diagram,
# the simple-shear test of what reaches a fit, and the reader of stored runs it works on. Served
# by the server; no JSON, no SQL, no HTTP here.
add_library(granular_analysis STATIC
  campaign_analysis.cpp
  crossovers.cpp
  fit_curves.cpp
  gamma_pdf_fit.cpp
  least_squares.cpp
  observations.cpp
  power_laws.cpp
  readings.cpp
  refinement.cpp
  refinement_extension.cpp
  refinement_new_S.cpp
  refinement_proposal.cpp
  refinement_steps.cpp
  simple_shear.cpp
  store_reader.cpp)
target_include_directories(granular_analysis PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(granular_analysis PUBLIC granular_engine granular_store Eigen3::Eigen)
