/* cortex-m-rt's `device` feature includes this file for the weak aliases of a device crate's
   interrupt handlers. Every interrupt of this firmware goes to DefaultHandler
   (src/vectors.rs), so there are none. */
