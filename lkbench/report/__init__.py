"""Reporting: pure functions of finished cell records. Statistics (rliable's IQM and
bootstrap intervals), leaderboard tables, the paper's claims with computed verdicts,
figures, the web page, and ``publish`` that writes them all."""
