mogras_unit_test(test_viz SOURCES test_viz.cpp LIBS mogras_viz)
# The viewer files are written through the HDF5 layer, which needs MPI initialised.
mogras_mpi_test(test_xdmf SOURCES test_xdmf.cpp LIBS mogras_viz mogras_h5 RANKS 1)
