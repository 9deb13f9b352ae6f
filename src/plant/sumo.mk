# src/plant/sumo.mk - the SUMO shim, the only C++ in cavsim (included by the Makefile).
#
# src/plant/sumo_shim.cpp is compiled twice: against libsumo (SUMO in this
# process) and against libtraci (SUMO as a separate process over TCP).
# Each build is a shared module, $(BUILD)/lib/cavsim-sumo-<backend>.so,
# exporting one table (sumo_shim_libsumo_ops, sumo_shim_traci_ops); the
# program loads the one --sumo-backend names when a SUMO plant opens
# (src/plant/sumo_load.c), so SUMO's ~220 libraries are loaded only then.
# Both modules carry their own copy of src/plant/sumo_spawn.c (compiled -fPIC),
# the one way cavsim starts a SUMO program.

SUMO_MODULES = $(BUILD)/lib/cavsim-sumo-libsumo.so $(BUILD)/lib/cavsim-sumo-traci.so

$(BUILD)/obj/plant/sumo_shim_libsumo.o: src/plant/sumo_shim.cpp src/plant/sumo_shim.h src/plant/sumo_spawn.h
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) -fPIC -DSHIM_LIBSUMO -c $< -o $@

$(BUILD)/obj/plant/sumo_shim_traci.o: src/plant/sumo_shim.cpp src/plant/sumo_shim.h src/plant/sumo_spawn.h
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) -fPIC -DSHIM_TRACI -c $< -o $@

$(BUILD)/obj/plant/sumo_spawn_pic.o: src/plant/sumo_spawn.c src/plant/sumo_spawn.h
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -fPIC -fvisibility=hidden -c $< -o $@

$(BUILD)/lib/cavsim-sumo-libsumo.so: $(BUILD)/obj/plant/sumo_shim_libsumo.o $(BUILD)/obj/plant/sumo_spawn_pic.o
	@mkdir -p $(dir $@)
	$(CXX) $(LDFLAGS) -shared -o $@ $^ -lsumocpp

$(BUILD)/lib/cavsim-sumo-traci.so: $(BUILD)/obj/plant/sumo_shim_traci.o $(BUILD)/obj/plant/sumo_spawn_pic.o
	@mkdir -p $(dir $@)
	$(CXX) $(LDFLAGS) -shared -o $@ $^ -ltracicpp

-include $(BUILD)/obj/plant/sumo_shim_libsumo.d $(BUILD)/obj/plant/sumo_shim_traci.d $(BUILD)/obj/plant/sumo_spawn_pic.d
