# sumo_net/net.mk - the SUMO network, generated from plain XML (included by
# the Makefile).  Generated files live in $(BUILD)/sumo and are never
# committed; the SUMO plant finds them at run time as
# build/sumo/freeway.net.xml (+ vtypes.add.xml beside it), or wherever
# --sumo-net points.

NET_FILES = $(BUILD)/sumo/freeway.net.xml $(BUILD)/sumo/vtypes.add.xml

$(BUILD)/sumo/freeway.net.xml: sumo_net/freeway.nod.xml sumo_net/freeway.edg.xml
	@mkdir -p $(dir $@)
	SUMO_HOME=$${SUMO_HOME:-/usr/share/sumo} netconvert \
	    --node-files sumo_net/freeway.nod.xml --edge-files sumo_net/freeway.edg.xml \
	    --no-turnarounds true -o $@

$(BUILD)/sumo/vtypes.add.xml: sumo_net/vtypes.add.xml
	@mkdir -p $(dir $@)
	cp $< $@
