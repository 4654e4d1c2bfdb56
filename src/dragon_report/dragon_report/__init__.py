"""
Bench Dragon report: the contest's answers from the pure cores and every file made of them.

Pure: no rclpy (it reads the graph's parameter files and bags' results as plain data). Modules:

- ``report_config``     ``ReportConfig``: what the report computes
- ``answers``           each contest question answered by the cores
- ``dragon_params``     the dragon the graph's parameter files and ``-p`` describe
- ``contest_tables``    the contest's table layouts, written as .xlsx and .csv
- ``contest_files``     which answer goes into which contest file (result1/2/4)
- ``plots``             the matplotlib drawings, one PNG each
- ``figure_files``      which answer is drawn into which PNG of ``figures/``
- ``animation``         the coil-in and turnaround GIFs
- ``summary``           summary.md, its sections in order
- ``answer_table``      its answers beside the paper's figures, and why they differ
- ``sample_values``     its sample rows of the contest's tables
- ``dragon_text``       a dragon in words: its arcs (R1 .. Rn), its keys not the contest's
- ``graph_record``      ``GraphRecord``: what the main job's graph adds to it
- ``markdown_table``    the rows of summary.md's and the paper comparison's tables
- ``run_folder``        a run folder, and the whole report written into it
- ``paper_values``      the source paper's figures, the one registry every module reads
- ``paper_tables_check``, ``paper_methods``, ``paper_comparison``, ``paper_markdown``
                        the source paper's numbers beside ours
- ``dragon_answer``     the executable: one contest question per process
"""
