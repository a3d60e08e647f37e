"""The reports: a campaign's reports/<campaign-id>/index.{md,html} and its
figures (`sphsw-validate report` redraws one), and the one template
engine both it and validate compare's report use.

  campaign_report  the campaign's report from its metrics.json
  figures          maps, convergence, speed against error, conservation
  diagnostics      particle disorder, remaps, W6's wave over time
  render           Jinja2 over templates/ (the index files, their stylesheets)
  folder           a report folder written whole
"""
