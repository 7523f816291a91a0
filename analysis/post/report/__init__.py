"""Markdown and HTML report of a study (a results table of ``powderpack batch``).

Command line::

    python -m analysis.post.report --results RESULTS.csv --out docs/results.md
        [--figures figures/] [--paper-cost results/paper_cost.json] [--make-figures]
        [--previous RESULTS_CSV] [--pouring RESULTS_CSV]

writes the generated part of ``docs/results.md`` and, beside it, ``docs/results.html``,
which embeds the figure PNGs found in ``--figures`` (Figs. 1-4 of :mod:`analysis.post.figures`)
by relative paths.  Where the Markdown file exists and holds the lines
:data:`GENERATED_BEGIN` and :data:`GENERATED_END`, only the text between them is replaced
and the hand-written text around them is kept; otherwise the whole file is written.

Modules: :mod:`.document` (the blocks and their Markdown and HTML), :mod:`.text` (table
cells), one module per section (:mod:`.findings`: the numbered findings; :mod:`.samples`: packing fraction per sample and model
beside the experiment; :mod:`.fits`: the Eq. 12 fits with each model set's RMS distance to
the experiment and, with ``--previous``, that of a compared table;
:mod:`.gallery`: the figures; :mod:`.pouring`: packing under a release speed, with
``--pouring``; :mod:`.structure`: the packing structure; :mod:`.settings`:
the run settings and provenance; :mod:`.costs`: the measured cost of the runs and, when
the file exists, "Cost of the paper preset"; :mod:`.convergence`: the stiffness
convergence), :mod:`.writer` (the report assembled and written) and :mod:`.command` (the
command line).

The HTML is written with the standard library and :meth:`pandas.DataFrame.to_html` only.
Units: micrometres for sizes, SI otherwise (times in the tables are converted to ns, ms,
min as labelled).
"""
from analysis.post.report.command import main
from analysis.post.report.convergence import convergence_section
from analysis.post.report.costs import measured_cost_section, paper_cost_section
from analysis.post.report.document import render_html, render_markdown
from analysis.post.report.findings import findings_section
from analysis.post.report.fits import fit_section
from analysis.post.report.gallery import FIGURE_CAPTIONS, figure_section
from analysis.post.report.pouring import pouring_section
from analysis.post.report.samples import sample_section
from analysis.post.report.settings import provenance_section, settings_section
from analysis.post.report.structure import STRUCTURE_CAPTIONS, structure_section
from analysis.post.report.text import distinct_values
from analysis.post.report.writer import (DEFAULT_CONVERGENCE, DEFAULT_OUT, DEFAULT_PAPER_COST,
                                         GENERATED_BEGIN, GENERATED_END, GENERATED_MARKERS,
                                         build_report, publish_generated, splice_generated,
                                         write_generated, write_report)

__all__ = ["build_report", "write_report", "main", "splice_generated", "write_generated",
           "publish_generated",
           "GENERATED_MARKERS", "render_markdown",
           "render_html", "findings_section", "sample_section", "fit_section", "figure_section",
           "structure_section", "settings_section", "provenance_section",
           "measured_cost_section", "paper_cost_section", "convergence_section", "pouring_section",
           "distinct_values", "FIGURE_CAPTIONS", "STRUCTURE_CAPTIONS", "GENERATED_BEGIN",
           "GENERATED_END", "DEFAULT_OUT", "DEFAULT_PAPER_COST", "DEFAULT_CONVERGENCE"]
