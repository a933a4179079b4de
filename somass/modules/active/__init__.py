"""Chapter 6's modules: active mobile stereo vision (thesis §6, §7.5, appendix A).

The Adept carries the stereo head; the RTX manipulates.  The head's ground
motions (``head_*.py``) move it tangentially, up and down, and in and out
along its line of sight while ``head-centre`` keeps the target in the middle
of the view (§6.4, figure 6-3); the view modules choose the views (an
occlusion-free one, one facing the blocks, a close-up, a side view along the
gap), and the mating modules put one block on the other under visual
feedback (§6.6, §6.7).  One concept per file.
"""
