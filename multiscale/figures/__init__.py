"""Figures (matplotlib): galleries of packings, curves of studies.

No module here selects a matplotlib backend, at import or later: figures are
:class:`matplotlib.figure.Figure` objects drawn on their own Agg canvas
(:func:`multiscale.figures.canvas.new_figure`), so importing the package leaves a
user's interactive backend alone. Other packages draw through the same two calls::

    from multiscale.figures.canvas import new_figure, save_png
    fig, axes = new_figure(1, 2, (10.0, 4.0))
    axes[0, 0].plot(x, y)
    save_png(fig, "curve.png")
"""
