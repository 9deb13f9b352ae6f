# src/api/install.mk - make install (included by the Makefile).
#
#   make install PREFIX=/usr/local      (DESTDIR=... for a staged install)
#
# installs what a program or the Python package needs outside the checkout:
#   $(LIBDIR)/libcavsim.so.$(VERSION), with its soname link libcavsim.so.1
#       and the development link libcavsim.so
#   $(LIBDIR)/cavsim/cavsim-sumo-{libsumo,traci}.so   the SUMO shim modules
#       (libcavsim finds them beside itself: src/plant/sumo_load.c)
#   $(INCLUDEDIR)/cavsim.h, $(PKGCONFIGDIR)/cavsim.pc
#       (cc prog.c $$(pkg-config --cflags --libs cavsim))
#   $(DATADIR)/scenarios/*.ini and $(DATADIR)/sumo/ (the networks of
#       build/sumo/, the vehicle types, the sumo-gui view, the ring): the
#       Python package finds DATADIR as ../share/cavsim from the library it
#       loads (python/cavsim/_paths.py), a C program as
#       $$(pkg-config --variable=datadir cavsim)
# make install-runtime is the same without the header and cavsim.pc (what
# the Python wheel bundles: setup.py).  make uninstall removes what install wrote.

PREFIX       ?= /usr/local
LIBDIR       ?= $(PREFIX)/lib
INCLUDEDIR   ?= $(PREFIX)/include
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig
DATADIR      ?= $(PREFIX)/share/cavsim
INSTALL_NET   = $(filter-out %.nod.xml %.edg.xml,$(NET_FILES))

.PHONY: install install-runtime uninstall
install-runtime: $(BUILD)/libcavsim.so $(SUMO_MODULES) $(NET_FILES)
	install -d $(DESTDIR)$(LIBDIR)/cavsim $(DESTDIR)$(DATADIR)/scenarios $(DESTDIR)$(DATADIR)/sumo
	install -m 755 $(BUILD)/libcavsim.so $(DESTDIR)$(LIBDIR)/libcavsim.so.$(VERSION)
	ln -sf libcavsim.so.$(VERSION) $(DESTDIR)$(LIBDIR)/libcavsim.so.1
	ln -sf libcavsim.so.1 $(DESTDIR)$(LIBDIR)/libcavsim.so
	install -m 755 $(SUMO_MODULES) $(DESTDIR)$(LIBDIR)/cavsim/
	install -m 644 scenarios/*.ini $(DESTDIR)$(DATADIR)/scenarios/
	install -m 644 $(INSTALL_NET) $(DESTDIR)$(DATADIR)/sumo/

install: install-runtime
	install -d $(DESTDIR)$(INCLUDEDIR) $(DESTDIR)$(PKGCONFIGDIR)
	install -m 644 include/cavsim.h $(DESTDIR)$(INCLUDEDIR)/
	sed -e 's|@PREFIX@|$(PREFIX)|; s|@LIBDIR@|$(LIBDIR)|; s|@INCLUDEDIR@|$(INCLUDEDIR)|' \
	    -e 's|@DATADIR@|$(DATADIR)|; s|@VERSION@|$(VERSION)|' src/api/cavsim.pc.in \
	    > $(DESTDIR)$(PKGCONFIGDIR)/cavsim.pc
	@echo "make install: libcavsim $(VERSION) in $(DESTDIR)$(LIBDIR), data in $(DESTDIR)$(DATADIR)"

uninstall:
	rm -f $(DESTDIR)$(LIBDIR)/libcavsim.so.$(VERSION) $(DESTDIR)$(LIBDIR)/libcavsim.so.1 \
	    $(DESTDIR)$(LIBDIR)/libcavsim.so $(DESTDIR)$(INCLUDEDIR)/cavsim.h \
	    $(DESTDIR)$(PKGCONFIGDIR)/cavsim.pc
	rm -rf $(DESTDIR)$(LIBDIR)/cavsim $(DESTDIR)$(DATADIR)
