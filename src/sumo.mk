# src/sumo.mk - the SUMO shim, the only C++ in cavsim (included by the Makefile).
#
# src/sumo_shim.cpp is compiled twice: against libsumo (SUMO in this
# process) and against libtraci (SUMO as a separate process over TCP).  The
# two objects export different tables (sumo_shim_libsumo_ops,
# sumo_shim_traci_ops) and link into one binary together with both
# libraries; the backend is picked at run time (--sumo-backend).

SHIM_OBJS = $(BUILD)/obj/sumo_shim_libsumo.o $(BUILD)/obj/sumo_shim_traci.o
SHIM_LIBS = -lsumocpp -ltracicpp

$(BUILD)/obj/sumo_shim_libsumo.o: src/sumo_shim.cpp src/sumo_shim.h
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) -DSHIM_LIBSUMO -c $< -o $@

$(BUILD)/obj/sumo_shim_traci.o: src/sumo_shim.cpp src/sumo_shim.h
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) -DSHIM_TRACI -c $< -o $@

-include $(SHIM_OBJS:.o=.d)
