"""rip_ident: identify P1..P7 of your rig from recorded experiments (see README)."""
