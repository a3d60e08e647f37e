"""Two revisions' campaigns run by run (`sphsw-validate compare`), and
run files compared bit for bit (`sphsw-validate bitwise`).

  command     the comparison's steps (compare.main)
  sides       what BASE and HEAD are
  ruler       whose validate/, tiers, catalog and references judge both
  revisions   worktrees and builds of revisions, in the compare cache
  campaigns   each side's campaign, the analytic references made the same
  identical   whether two runs' files hold the same values
  bitwise     the bitwise comparison of two run files
  classify    each run's class and the round-off tolerance
  result      the comparison as one dict (compare.json)
  wording     its cells and sentences
  terminal    the table printed
  report      index.md, index.html and the figures of --report-dir
"""
