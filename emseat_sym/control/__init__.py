"""Control laws for any plant: tracking by feedback linearization and pole placement,
with python-control's verdict (:mod:`emseat_sym.control.tracking`)."""
