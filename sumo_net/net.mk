# sumo_net/net.mk - the SUMO network, generated from plain XML (included by
# the Makefile).  Generated files live in $(BUILD)/sumo and are never
# committed; the SUMO plant finds them at run time as
# build/sumo/freeway.net.xml (+ vtypes.add.xml, field.ini's
# vtypes_field.add.xml and the sumo-gui view gui.view.xml beside it), or
# wherever --sumo-net points.  Networks for
# other road lengths are built by cavsim itself beside it (src/sumo_net.c).

NET_FILES = $(BUILD)/sumo/freeway.net.xml $(BUILD)/sumo/vtypes.add.xml \
            $(BUILD)/sumo/vtypes_field.add.xml $(BUILD)/sumo/gui.view.xml

$(BUILD)/sumo/freeway.net.xml: sumo_net/freeway.nod.xml sumo_net/freeway.edg.xml
	@mkdir -p $(dir $@)
	SUMO_HOME=$${SUMO_HOME:-/usr/share/sumo} netconvert \
	    --node-files sumo_net/freeway.nod.xml --edge-files sumo_net/freeway.edg.xml \
	    --no-turnarounds true -o $@

$(BUILD)/sumo/vtypes.add.xml: sumo_net/vtypes.add.xml
	@mkdir -p $(dir $@)
	cp $< $@

# scenarios/field.ini's drivers (sumo_drivers = field): EIDM humans, IDM CAVs
$(BUILD)/sumo/vtypes_field.add.xml: sumo_net/vtypes_field.add.xml
	@mkdir -p $(dir $@)
	cp $< $@

$(BUILD)/sumo/gui.view.xml: sumo_net/gui.view.xml
	@mkdir -p $(dir $@)
	cp $< $@

# The ring of Sugiyama et al. and Stern et al. (cavsim ring, src/plant/sumo_ring.c):
# 260 m single lane; other lengths are built by cavsim beside it (ring_<L>m.net.xml).
RING_FILES = $(BUILD)/sumo/ring.net.xml $(BUILD)/sumo/ring.rou.xml
NET_FILES += $(RING_FILES)

$(BUILD)/sumo/ring.net.xml: sumo_net/ring.nod.xml sumo_net/ring.edg.xml
	@mkdir -p $(dir $@)
	SUMO_HOME=$${SUMO_HOME:-/usr/share/sumo} netconvert \
	    --node-files sumo_net/ring.nod.xml --edge-files sumo_net/ring.edg.xml \
	    --no-turnarounds true --junctions.corner-detail 0 --junctions.limit-turn-speed -1 \
	    -o $@

$(BUILD)/sumo/ring.rou.xml: sumo_net/ring.rou.xml
	@mkdir -p $(dir $@)
	cp $< $@
