"""rip_ident: identify P1..P7 of your rig from recorded experiments (docs/how-to/identify.md)."""
