"""Chapter 7's analysis of the behavioural modules and the plans that call them, generated (thesis §7).

The thesis analyses its programs by hand along three lines (§7 intro, §1.6):
the connections between modules (what they assume of the world and of each
other), the coupling of sensing and action inside each, and how they
communicate.  Here the registry's specifications are the data and the
analysis is computed: one concept a file — the fact vocabulary
(:mod:`.facts`), coupling and sensors (:mod:`.coupling`), prior knowledge
(:mod:`.prior`), the hierarchy and its levels (:mod:`.hierarchy`), the
classification of figure 7-4 (:mod:`.classify`), a plan's calls, connections
and world walk (:mod:`.plan`, :mod:`.connections`, :mod:`.world`), the
catalogue lint (:mod:`.lint`), the sizes of §7.8 (:mod:`.size`), what the
thesis states to compare with (:mod:`.thesis`), the report and its formats
(:mod:`.report`, :mod:`.markdown`) and the picture (:mod:`.picture`).
Importing this package does nothing.
"""
