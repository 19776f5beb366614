"""The input files' parts below the loaders (:mod:`sizer.architecture`, :mod:`sizer.constraints`).

rotor : the canonical rotor, segments, disks and bearings as lists, and the FE rotor built from it
nsa : the two-part NSA form, a preset that expands into the canonical lists
fan : the [fan] table's three methods
checks : cross-checks between keys shared by the forms
constraint_schema : the keys of a constraint-set file
"""
