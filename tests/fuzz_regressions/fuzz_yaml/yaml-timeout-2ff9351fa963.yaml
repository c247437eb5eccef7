 \2lo
2lo

0 \2lo
# `The pa#per'ax_iter'ax_itecal

!,
					e.

(






ecal

!.
					e fax_itecal

	e fax_ia
...