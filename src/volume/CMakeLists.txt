scrim_part(volume SOURCES scalar_type.cpp volume.cpp gzip_stream.cpp data_layout.cpp
           raw_source.cpp nrrd_source.cpp vti_source.cpp vti_xml.cpp vti_bytes.cpp hdf5_source.cpp synthetic.cpp open_volume.cpp
           netcdf_source.cpp mirrored_region.cpp volume_series.cpp file_series.cpp collection_series.cpp
           DEPS scrim_base ZLIB::ZLIB OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
if(SCRIM_HAVE_HDF5)
  target_compile_definitions(scrim_volume PRIVATE SCRIM_HAVE_HDF5 $<$<BOOL:${HDF5_IS_PARALLEL}>:SCRIM_HDF5_PARALLEL>)
  target_include_directories(scrim_volume PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(scrim_volume PRIVATE ${HDF5_C_LIBRARIES})
  if(HDF5_IS_PARALLEL)
    # Parallel HDF5's headers include <mpi.h>, which FindHDF5 does not add; the reader also asks
    # MPI_Initialized whether to open files through MPI-IO.
    find_package(MPI REQUIRED COMPONENTS C)
    target_link_libraries(scrim_volume PRIVATE MPI::MPI_C)
  endif()
endif()
# NetCDF (time series with a time dimension, CF grids): Debian's libnetcdf (NetCDF-3 and -4).
if(SCRIM_HAVE_NETCDF)
  target_compile_definitions(scrim_volume PRIVATE SCRIM_HAVE_NETCDF)
  target_link_libraries(scrim_volume PRIVATE PkgConfig::NETCDF)
endif()
