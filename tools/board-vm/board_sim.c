// SPDX-License-Identifier: MIT
// SPDX-License-Identifier: GPL-2.0
/*
 * fixel_board_sim: the wires of an SPI panel inside the emulated board, for tools/board-vm/run.sh.
 *
 * The virt machine has no SPI controller and Debian's kernels have no gpio-sim, so this module gives the guest the
 * two things a panel hangs off: a GPIO chip of four output lines (D/C, reset, backlight, spare) and an SPI
 * controller with one device, which init.sh binds to the kernel's own spidev driver. fixel-run then drives the
 * panel through the real /dev/spidevB.0 and /dev/gpiochipN, their ioctls and libgpiod; only what would be copper
 * is simulated here: every transfer's bytes are kept with the line levels at that moment, in order, for the host
 * to replay into tests/panel_emulator.h.
 *
 * debugfs (fixel_board_sim/):
 *   wire     read: the record of everything sent; write anything: start a new record
 *   lines    the line levels now, one digit per line ("0110": D/C low, reset high, backlight high, spare low)
 *   dropped  records that did not fit in the buffer (wire_bytes, module parameter); the host fails when not 0
 *
 * The record, little-endian, one 24-byte header per event, the bytes of an SPI transfer after its header:
 *   u64 time_ns   ktime_get_ns() at the event: the replay checks the datasheet delays on the real elapsed time
 *   u32 length    bytes following (SPI), 0 (GPIO)
 *   u32 speed_hz  the transfer's clock (SPI), 0 (GPIO)
 *   u8  kind      'S' SPI transfer, 'G' a line set
 *   u8  lines     the line levels, bit N for line N, after the event
 *   u8  line      the line set ('G'), 0 ('S')
 *   u8  mode      the device's SPI mode 0..3 ('S'), 0 ('G')
 *   u32 reserved  0
 *
 * The controller is a picky one, so that fixel-run's refusals are met on a real kernel: it clocks mode 0 only
 * (mode_bits 0: the SPI core refuses modes 1..3 with EINVAL) and no slower than 1 MHz (its setup refuses lower
 * clocks with EINVAL, as spidev's SPI_IOC_WR_MAX_SPEED_HZ passes on); faster requests are held at 125 MHz by the
 * core, as on a Raspberry Pi.
 */
#include <linux/debugfs.h>
#include <linux/gpio/driver.h>
#include <linux/module.h>
#include <linux/mutex.h>
#include <linux/platform_device.h>
#include <linux/spi/spi.h>
#include <linux/timekeeping.h>
#include <linux/vmalloc.h>

#define SIM_NAME "fixel_board_sim"
#define SIM_LINES 4
#define SIM_MIN_HZ 1000000u
#define SIM_MAX_HZ 125000000u

static unsigned int wire_bytes = 8 << 20;
module_param(wire_bytes, uint, 0444);
MODULE_PARM_DESC(wire_bytes, "Size of the record buffer in bytes (default 8 MiB)");

struct sim_header {
	__le64 time_ns;
	__le32 length;
	__le32 speed_hz;
	u8 kind;
	u8 lines;
	u8 line;
	u8 mode;
	__le32 reserved;
} __packed;

static struct {
	struct mutex lock; /* the record and the levels: SPI transfers and line sets come from different threads */
	u8 *wire;
	size_t used;
	u64 dropped;
	u8 levels;
	struct platform_device *pdev;
	struct gpio_chip chip;
	struct spi_controller *ctlr;
	struct spi_device *spi;
	struct dentry *dir;
} sim;

/* Appends one record; a record that does not fit whole is counted and left out. Caller holds sim.lock. */
static void record(u8 kind, u8 line, const struct spi_device *spi, const void *data, u32 length, u32 speed_hz)
{
	struct sim_header h = {
		.time_ns = cpu_to_le64(ktime_get_ns()),
		.length = cpu_to_le32(length),
		.speed_hz = cpu_to_le32(speed_hz),
		.kind = kind,
		.lines = sim.levels,
		.line = line,
		.mode = spi ? (u8)(spi->mode & SPI_MODE_X_MASK) : 0,
	};

	if (sizeof(h) + length > wire_bytes - sim.used) {
		sim.dropped++;
		return;
	}
	memcpy(sim.wire + sim.used, &h, sizeof(h));
	if (length)
		memcpy(sim.wire + sim.used + sizeof(h), data, length);
	sim.used += sizeof(h) + length;
}

/* --- The GPIO chip: outputs only, levels kept and recorded at every set. */

static int sim_get_direction(struct gpio_chip *gc, unsigned int offset)
{
	return GPIO_LINE_DIRECTION_OUT;
}

static int sim_direction_input(struct gpio_chip *gc, unsigned int offset)
{
	return -EINVAL; /* a panel's lines are outputs; nothing drives them back */
}

static void sim_set(struct gpio_chip *gc, unsigned int offset, int value)
{
	mutex_lock(&sim.lock);
	if (value)
		sim.levels |= BIT(offset);
	else
		sim.levels &= ~BIT(offset);
	record('G', (u8)offset, NULL, NULL, 0, 0);
	mutex_unlock(&sim.lock);
}

static int sim_direction_output(struct gpio_chip *gc, unsigned int offset, int value)
{
	sim_set(gc, offset, value);
	return 0;
}

static int sim_get(struct gpio_chip *gc, unsigned int offset)
{
	int level;

	mutex_lock(&sim.lock);
	level = !!(sim.levels & BIT(offset));
	mutex_unlock(&sim.lock);
	return level;
}

static const char *const sim_line_names[SIM_LINES] = { "DC", "RESET", "BACKLIGHT", "SPARE" };

/* --- The SPI controller. */

static int sim_spi_setup(struct spi_device *spi)
{
	if (spi->max_speed_hz < SIM_MIN_HZ) {
		dev_dbg(&spi->dev, "%u Hz is below this controller's %u Hz\n", spi->max_speed_hz, SIM_MIN_HZ);
		return -EINVAL;
	}
	return 0;
}

static int sim_transfer_one(struct spi_controller *ctlr, struct spi_device *spi, struct spi_transfer *xfer)
{
	if (xfer->rx_buf)
		memset(xfer->rx_buf, 0xff, xfer->len); /* MISO idles high: a panel that is only written answers nothing */
	if (!xfer->tx_buf)
		return 0;
	mutex_lock(&sim.lock);
	record('S', 0, spi, xfer->tx_buf, xfer->len, xfer->speed_hz);
	mutex_unlock(&sim.lock);
	return 0; /* done: 0 tells the core the transfer is complete */
}

/* --- debugfs. */

static ssize_t wire_read(struct file *file, char __user *buf, size_t count, loff_t *pos)
{
	ssize_t n;

	mutex_lock(&sim.lock);
	n = simple_read_from_buffer(buf, count, pos, sim.wire, sim.used);
	mutex_unlock(&sim.lock);
	return n;
}

static ssize_t wire_write(struct file *file, const char __user *buf, size_t count, loff_t *pos)
{
	mutex_lock(&sim.lock);
	sim.used = 0;
	sim.dropped = 0;
	mutex_unlock(&sim.lock);
	return count;
}

static const struct file_operations wire_fops = {
	.owner = THIS_MODULE,
	.read = wire_read,
	.write = wire_write,
	.llseek = default_llseek,
};

static ssize_t lines_read(struct file *file, char __user *buf, size_t count, loff_t *pos)
{
	char text[SIM_LINES + 1];
	int i;

	mutex_lock(&sim.lock);
	for (i = 0; i < SIM_LINES; i++)
		text[i] = sim.levels & BIT(i) ? '1' : '0';
	mutex_unlock(&sim.lock);
	text[SIM_LINES] = '\n';
	return simple_read_from_buffer(buf, count, pos, text, sizeof(text));
}

static const struct file_operations lines_fops = {
	.owner = THIS_MODULE,
	.read = lines_read,
	.llseek = default_llseek,
};

/* --- Module. */

static int __init sim_init(void)
{
	struct spi_board_info info = {
		.modalias = "fixel-panel", /* no driver has this name: init.sh binds spidev through driver_override */
		.max_speed_hz = SIM_MAX_HZ,
		.chip_select = 0,
		.mode = SPI_MODE_0,
	};
	int ret;

	mutex_init(&sim.lock);
	sim.wire = vmalloc(wire_bytes);
	if (!sim.wire)
		return -ENOMEM;

	sim.pdev = platform_device_register_simple(SIM_NAME, PLATFORM_DEVID_NONE, NULL, 0);
	if (IS_ERR(sim.pdev)) {
		ret = PTR_ERR(sim.pdev);
		goto free_wire;
	}

	sim.chip.label = SIM_NAME;
	sim.chip.parent = &sim.pdev->dev;
	sim.chip.owner = THIS_MODULE;
	sim.chip.base = -1;
	sim.chip.ngpio = SIM_LINES;
	sim.chip.names = sim_line_names;
	sim.chip.can_sleep = true; /* the levels are under a mutex */
	sim.chip.get_direction = sim_get_direction;
	sim.chip.direction_input = sim_direction_input;
	sim.chip.direction_output = sim_direction_output;
	sim.chip.get = sim_get;
	sim.chip.set = sim_set;
	ret = gpiochip_add_data(&sim.chip, NULL);
	if (ret)
		goto unregister_pdev;

	sim.ctlr = spi_alloc_master(&sim.pdev->dev, 0);
	if (!sim.ctlr) {
		ret = -ENOMEM;
		goto remove_chip;
	}
	sim.ctlr->bus_num = -1;
	sim.ctlr->num_chipselect = 1;
	sim.ctlr->mode_bits = 0; /* mode 0 only */
	sim.ctlr->bits_per_word_mask = SPI_BPW_MASK(8);
	sim.ctlr->min_speed_hz = SIM_MIN_HZ;
	sim.ctlr->max_speed_hz = SIM_MAX_HZ;
	sim.ctlr->setup = sim_spi_setup;
	sim.ctlr->transfer_one = sim_transfer_one;
	ret = spi_register_controller(sim.ctlr);
	if (ret) {
		spi_controller_put(sim.ctlr);
		goto remove_chip;
	}
	sim.spi = spi_new_device(sim.ctlr, &info);
	if (!sim.spi) {
		ret = -ENODEV;
		goto unregister_ctlr;
	}

	sim.dir = debugfs_create_dir(SIM_NAME, NULL);
	debugfs_create_file("wire", 0600, sim.dir, NULL, &wire_fops);
	debugfs_create_file("lines", 0400, sim.dir, NULL, &lines_fops);
	debugfs_create_u64("dropped", 0400, sim.dir, &sim.dropped);
	dev_info(&sim.pdev->dev, "SPI bus %d, GPIO lines %d..%d, %u record bytes\n", sim.ctlr->bus_num,
		 sim.chip.base, sim.chip.base + SIM_LINES - 1, wire_bytes);
	return 0;

unregister_ctlr:
	spi_unregister_controller(sim.ctlr);
remove_chip:
	gpiochip_remove(&sim.chip);
unregister_pdev:
	platform_device_unregister(sim.pdev);
free_wire:
	vfree(sim.wire);
	return ret;
}

static void __exit sim_exit(void)
{
	debugfs_remove_recursive(sim.dir);
	spi_unregister_controller(sim.ctlr); /* and its device */
	gpiochip_remove(&sim.chip);
	platform_device_unregister(sim.pdev);
	vfree(sim.wire);
}

module_init(sim_init);
module_exit(sim_exit);
MODULE_DESCRIPTION("The SPI and GPIO wires of a panel, recorded, for fixel's emulated board");
MODULE_LICENSE("GPL");
